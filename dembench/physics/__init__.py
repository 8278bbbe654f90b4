"""Contact forces (Hertz-Mindlin with damping), contact history, time integration, material constants."""
from .history import ContactHistory
from .material import ContactLaw, CriticalStep, critical_time_step, damping_for_restitution

__all__ = ["ContactHistory", "ContactLaw", "CriticalStep", "critical_time_step", "damping_for_restitution"]
