"""Teachers: who gives demonstrations to the learners that take them (paper §4): the teachers
(``teachers``), recorded demonstrations (``files``), teachers from a configuration (``factory``)."""

from sgim.teaching.factory import TEACHING_LEARNERS, TeacherParams, make_teacher
from sgim.teaching.files import load_demonstrations
from sgim.teaching.teachers import FileTeacher, ScriptedTeacher, Teacher, reached_mask

__all__ = [
    "TEACHING_LEARNERS",
    "FileTeacher",
    "ScriptedTeacher",
    "Teacher",
    "TeacherParams",
    "load_demonstrations",
    "make_teacher",
    "reached_mask",
]
