"""sgim: Socially Guided Intrinsic Motivation by Demonstration (Nguyen, Baranes & Oudeyer, 2011).

Learners that acquire an inverse model ``outcome -> action`` by self-generating goals where their
competence progresses (SAGG-RIAC) and, for SGIM-D, by taking demonstrations from a teacher.
"""

__version__ = "0.1.0"
