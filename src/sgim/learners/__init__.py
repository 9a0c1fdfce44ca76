"""Learners with ask/tell: random babbling, goal-random, SAGG-RIAC, SGIM-D, demonstrations
only, and the active learner SGIM-ACTS.

``make_learner(name, context, params)`` builds one by name from a dict of hyperparameters
(``sgim.learners.registry``); ``LEARNERS`` lists them all.
"""

from sgim.learners.base import Demonstration, Learner, LearnerContext, Proposal, Strategy
from sgim.learners.goal_random import GoalRandom
from sgim.learners.random import RandomBabbling
from sgim.learners.registry import LEARNERS, make_learner
from sgim.learners.sagg_riac import SaggRiac
from sgim.learners.sgim_acts import SgimActs
from sgim.learners.sgim_d import DemosOnly, SgimD

__all__ = [
    "LEARNERS",
    "Demonstration",
    "DemosOnly",
    "GoalRandom",
    "Learner",
    "LearnerContext",
    "Proposal",
    "RandomBabbling",
    "SaggRiac",
    "SgimActs",
    "SgimD",
    "Strategy",
    "make_learner",
]
