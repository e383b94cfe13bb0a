"""Time-domain runs: the finite track, vehicles and trains, Hertz contact, Newmark stepping and
the forces the track puts on the soil.
"""
