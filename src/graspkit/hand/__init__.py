"""Hand kinematics: fingers as product-of-exponentials chains, hands, loaders, shipped models."""

from graspkit.hand import models
from graspkit.hand.finger import Finger
from graspkit.hand.hand import Hand, IKResult
from graspkit.hand.loader import load

__all__ = ["Finger", "Hand", "IKResult", "load", "models"]
