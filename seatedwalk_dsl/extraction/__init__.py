"""Extraction (`sw extract`): states and thresholds written from free demonstrations.

One module per step: `recording` (a log as arrays: the operator's commanded joints, every
sensor and derived sensor, marks; the noise measured over still stretches), `segment`
(the stretches of ticks in which one thing moved: a target, a group, several targets in
a fixed ratio, or a posture), `align` (the repetitions, so that state i of each is the
same state), `exits` (the exit that explains where the operator stopped), `write` (the
`.sw` text and its thresholds), `report` (the candidates weighed, as text and plots).
"""
