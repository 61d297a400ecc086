"""Confirmation of a certificate by closed-loop simulation on an independent plant.

    plant.py      the true plant: the Pinocchio model at a parameter point, integrated through its ABA
    campaign.py   the adversarial campaign (`ClosedLoop`, `simulate`, `simulate_batch`, `run_campaign`) and
                  its checks
    batched.py    many runs integrated as one stacked system, each within its own tolerance
    recording.py  the rerun recording (simulation.rrd)
"""
