"""Closed-loop confirmation of certificates by adversarial simulation (not yet implemented)."""
