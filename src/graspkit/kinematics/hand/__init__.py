"""Hand kinematics: fingers as product-of-exponentials chains, hands, loaders, shipped models."""

from graspkit.kinematics.hand import models
from graspkit.kinematics.hand.finger import Finger
from graspkit.kinematics.hand.hand import Hand, IKResult
from graspkit.kinematics.hand.joints import Coupling, JointMap
from graspkit.kinematics.hand.loader import load

__all__ = ["Coupling", "Finger", "Hand", "IKResult", "JointMap", "load", "models"]
