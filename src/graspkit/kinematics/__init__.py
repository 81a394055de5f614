"""Kinematics: contacts that move, fingers and hands.

Rolling and sliding contact (:mod:`.rolling`, Montana's equations), fingers and
hands (:mod:`.hand`) and the grasp Ω = (G, FC, J_h) of a hand holding an object
(:mod:`.handgrasp`).
"""
