"""Confirmation of a certificate by closed-loop simulation on an independent plant.

    plant.py      the true plant: the Pinocchio model at a parameter point, integrated through its ABA
    campaign.py   the adversarial campaign (`ClosedLoop`, `simulate`, `run_campaign`) and its checks
    recording.py  the rerun recording (simulation.rrd)
"""
