"""Teaching panels: the web panel (default) and the keyboard panel.

Each is an operator for `runtime.teach.Teacher`: `poll(view)` hands over what the
person did since the last tick.
"""
