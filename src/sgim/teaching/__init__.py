"""Teachers: who gives demonstrations to the learners that take them (paper §4)."""

from sgim.teaching.teachers import (
    TEACHING_LEARNERS,
    FileTeacher,
    ScriptedTeacher,
    Teacher,
    TeacherParams,
    load_demonstrations,
    make_teacher,
    reached_mask,
)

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
