"""sgim: Socially Guided Intrinsic Motivation by Demonstration (Nguyen, Baranes & Oudeyer, 2011).

Learners that acquire an inverse model ``outcome -> action`` by self-generating goals where their
competence progresses (SAGG-RIAC) and, for SGIM-D, by taking demonstrations from a teacher.

Docstrings cite the paper's sections ("paper §5.2") and the sections of the algorithm and
protocol spec in ``docs/algorithms.md`` ("algorithms §2").
"""

__version__ = "0.1.0"
