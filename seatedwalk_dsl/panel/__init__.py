"""Teaching panels: the web panel (default), the keyboard panel, and teaching scripts (an
operator written down).

Each is an operator for `runtime.teaching.teacher.Teacher`: `poll(view)` hands over what the
person did since the last tick.
"""
