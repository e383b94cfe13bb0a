"""The time-stepping kernels' signatures and compile times, by variant of ``_steps``
(written by ``python -m clmfit.run.kernel_plan``: do not edit; see
:mod:`clmfit.run.kernel_plan`).
"""

#: The numba version they were recorded with.
NUMBA = '0.68.1'
#: One dict a variant (see :func:`clmfit.run.kernel_plan.variant`).
VARIANTS = ({'run': 'clm',
  'steps': "(int64, int64, NamedTuple((Array(float64, 2, 'C'), Array(int64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 2, 'C'), Array(float64, 3, 'C'), "
           "Array(int64, 2, 'C'), Array(int64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, "
           "1, 'C'), ), Moving), NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, "
           "'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), "
           "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), "
           "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), "
           ")), Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), "
           "Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, 'C'), "
           "Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), )), "
           "NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, "
           "'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, "
           "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, "
           "'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), )), Array(float64, 3, "
           "'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), none, "
           "Array(int64, 1, 'C'), none, none, ), Factor), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), "
           "Array(int64, 1, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), ), Operators), "
           "NamedTuple((Array(int64, 1, 'C'), Array(int64, 1, 'C'), float64, float64, int64, "
           "Array(float64, 1, 'C'), Array(float64, 1, 'C'), Array(float64, 2, 'C'), "
           "Array(float64, 1, 'C'), Array(int64, 1, 'C'), Array(float64, 1, 'C'), float64, ), "
           "Path), NamedTuple((Array(int64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, "
           "1, 'C'), Array(float64, 2, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), "
           "Array(float64, 2, 'C'), int64, Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
           "Array(int64, 1, 'C'), ), Records), none, none, none, )",
  'head_s': 0.904,
  'kernels': (('_move_column',
               0.101,
               ("(Array(float64, 1, 'C'), Array(float64, 1, 'C'), Array(int64, 1, 'C'), "
                "Array(int64, 1, 'C'), int64, int64, )",),
               ()),
              ('_clear_blocks', 0.06, ("(Array(float64, 2, 'C'), int64, int64, )",), ()),
              ('_apply_varying',
               0.396,
               ("(Array(int64, 1, 'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), "
                "Array(float64, 3, 'C'), int64, int64, Array(float64, 2, 'C'), Array(float64, "
                "2, 'C'), int64, int64, )",),
               ()),
              ('_apply',
               0.953,
               ("(Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), "
                "Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, "
                "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), "
                "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), "
                ")), )), Array(float64, 2, 'C'), Array(float64, 2, 'C'), int64, int64, )",),
               ('_apply_varying',)),
              ('_sweep',
               0.491,
               ("(Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                'int64, int64, IntegerLiteral(1), )',
                "(Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                'int64, int64, IntegerLiteral(-1), )'),
               ()),
              ('_block_peak', 0.104, ("(Array(float64, 2, 'C'), int64, int64, )",), ()),
              ('_unit_column',
               0.932,
               ("(NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, "
                "2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), "
                "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
                ")), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, "
                "'C'), )), )), Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, "
                "1, 'C'), Array(int64, 1, 'C'), none, Array(int64, 1, 'C'), none, none, ), "
                "Factor), none, none, none, int64, Array(float64, 1, 'C'), Array(float64, 1, "
                "'C'), int64, int64, Array(int64, 1, 'C'), )",),
               ('_clear_blocks', '_apply', '_sweep', '_block_peak')),
              ('_hermite', 0.168, ('(float64, float64, float64, )',), ()),
              ('_contact',
               0.162,
               ('(float64, float64, float64, float64, Omitted(1e-12), Omitted(50), )',),
               ()),
              ('_contacts',
               0.177,
               ("(float64, Array(float64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, 1, "
                "'C'), Array(float64, 1, 'C'), )",),
               ('_contact',)))},
 {'run': 'clm-extended',
  'steps': "(int64, int64, NamedTuple((Array(float64, 2, 'C'), Array(int64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 2, 'C'), Array(float64, 3, 'C'), "
           "Array(int64, 2, 'C'), Array(int64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, "
           "1, 'C'), ), Moving), NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, "
           "'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), "
           "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), "
           "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), "
           ")), Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), "
           "Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, 'C'), "
           "Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), )), "
           "NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, "
           "'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, "
           "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, "
           "'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), )), Array(float64, 3, "
           "'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), none, "
           "Array(int64, 1, 'C'), none, none, ), Factor), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), "
           "Array(int64, 1, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), ), Operators), "
           "NamedTuple((Array(int64, 1, 'C'), Array(int64, 1, 'C'), float64, float64, int64, "
           "Array(float64, 1, 'C'), Array(float64, 1, 'C'), Array(float64, 2, 'C'), "
           "Array(float64, 1, 'C'), Array(int64, 1, 'C'), Array(float64, 1, 'C'), float64, ), "
           "Path), NamedTuple((Array(int64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, "
           "1, 'C'), Array(float64, 2, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), "
           "Array(float64, 2, 'C'), int64, Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
           "Array(int64, 1, 'C'), ), Records), none, NamedUniTuple(Tuple((Tuple((int64, "
           "int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), "
           "Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), "
           "Array(int64, 3, 'C'), )), )), 3, Condensed), NamedTuple((Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), Array(int64, "
           "1, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, 2, 'C'), "
           "Array(int64, 1, 'C'), ), Band), )",
  'head_s': 0.781,
  'kernels': (('_move_column',
               0.079,
               ("(Array(float64, 1, 'C'), Array(float64, 1, 'C'), Array(int64, 1, 'C'), "
                "Array(int64, 1, 'C'), int64, int64, )",),
               ()),
              ('_clear_blocks', 0.049, ("(Array(float64, 2, 'C'), int64, int64, )",), ()),
              ('_apply_varying',
               0.318,
               ("(Array(int64, 1, 'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), "
                "Array(float64, 3, 'C'), int64, int64, Array(float64, 2, 'C'), Array(float64, "
                "2, 'C'), int64, int64, )",),
               ()),
              ('_apply',
               0.802,
               ("(Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), "
                "Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, "
                "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), "
                "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), "
                ")), )), Array(float64, 2, 'C'), Array(float64, 2, 'C'), int64, int64, )",),
               ('_apply_varying',)),
              ('_sweep',
               0.298,
               ("(Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                'int64, int64, IntegerLiteral(1), )',
                "(Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                'int64, int64, IntegerLiteral(-1), )'),
               ()),
              ('_band_sweeps',
               1.282,
               ("(NamedTuple((Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(float64, "
                "3, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(float64, 3, "
                "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), "
                "Array(int64, 1, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), "
                "Array(float64, 2, 'C'), Array(float64, 2, 'C'), Array(int64, 1, 'C'), ), "
                "Band), Array(int64, 1, 'C'), Array(float64, 2, 'C'), int64, int64, )",),
               ()),
              ('_block_peak', 0.095, ("(Array(float64, 2, 'C'), int64, int64, )",), ()),
              ('_unit_column',
               1.479,
               ("(NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, "
                "2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), "
                "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
                ")), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, "
                "'C'), )), )), Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, "
                "1, 'C'), Array(int64, 1, 'C'), none, Array(int64, 1, 'C'), none, none, ), "
                'Factor), none, NamedUniTuple(Tuple((Tuple((int64, int64, Array(int64, 1, '
                "'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), "
                ")), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, "
                "'C'), )), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, "
                "3, 'C'), )), )), 3, Condensed), NamedTuple((Array(float64, 3, 'C'), "
                "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
                "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
                "Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), "
                "Array(int64, 1, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                "Array(float64, 2, 'C'), Array(int64, 1, 'C'), ), Band), int64, "
                "Array(float64, 1, 'C'), Array(float64, 1, 'C'), int64, int64, Array(int64, "
                "1, 'C'), )",),
               ('_clear_blocks', '_apply', '_sweep', '_band_sweeps', '_block_peak')),
              ('_hermite', 0.157, ('(float64, float64, float64, )',), ()),
              ('_contact',
               0.124,
               ('(float64, float64, float64, float64, Omitted(1e-12), Omitted(50), )',),
               ()),
              ('_contacts',
               0.164,
               ("(float64, Array(float64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, 1, "
                "'C'), Array(float64, 1, 'C'), )",),
               ('_contact',)))},
 {'run': 'clm-chains',
  'steps': "(int64, int64, NamedTuple((Array(float64, 2, 'C'), Array(int64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 2, 'C'), Array(float64, 3, 'C'), "
           "Array(int64, 2, 'C'), Array(int64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, "
           "1, 'C'), ), Moving), NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, "
           "'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), "
           "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), "
           "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), "
           ")), Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), "
           "Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, 'C'), "
           "Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), )), "
           "NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, "
           "'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, "
           "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, "
           "'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), )), )), Array(float64, 3, "
           "'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), none, "
           "Array(int64, 1, 'C'), none, none, ), Factor), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, 1, 'C'), "
           "Array(int64, 1, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), ), Operators), "
           "NamedTuple((Array(int64, 1, 'C'), Array(int64, 1, 'C'), float64, float64, int64, "
           "Array(float64, 1, 'C'), Array(float64, 1, 'C'), Array(float64, 2, 'C'), "
           "Array(float64, 1, 'C'), Array(int64, 1, 'C'), Array(float64, 1, 'C'), float64, ), "
           "Path), NamedTuple((Array(int64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, "
           "1, 'C'), Array(float64, 2, 'C'), Array(int64, 1, 'C'), Array(int64, 1, 'C'), "
           "Array(float64, 2, 'C'), int64, Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
           "Array(int64, 1, 'C'), ), Records), none, NamedUniTuple(Tuple((Tuple((int64, "
           "int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), "
           "Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), "
           "Array(float64, 3, 'C'), )), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), "
           "Array(int64, 3, 'C'), )), )), 3, Condensed), none, )",
  'head_s': 0.906,
  'kernels': (('_move_column',
               0.11,
               ("(Array(float64, 1, 'C'), Array(float64, 1, 'C'), Array(int64, 1, 'C'), "
                "Array(int64, 1, 'C'), int64, int64, )",),
               ()),
              ('_clear_blocks', 0.159, ("(Array(float64, 2, 'C'), int64, int64, )",), ()),
              ('_apply_varying',
               0.27,
               ("(Array(int64, 1, 'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), "
                "Array(float64, 3, 'C'), int64, int64, Array(float64, 2, 'C'), Array(float64, "
                "2, 'C'), int64, int64, )",),
               ()),
              ('_apply',
               0.658,
               ("(Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, 2, 'C'), "
                "Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), Tuple((Array(int64, 1, "
                "'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), )), "
                "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, 'C'), "
                ")), )), Array(float64, 2, 'C'), Array(float64, 2, 'C'), int64, int64, )",),
               ('_apply_varying',)),
              ('_sweep',
               0.42,
               ("(Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                'int64, int64, IntegerLiteral(1), )',
                "(Array(float64, 3, 'C'), Array(int64, 1, 'C'), Array(float64, 2, 'C'), "
                'int64, int64, IntegerLiteral(-1), )'),
               ()),
              ('_block_peak', 0.095, ("(Array(float64, 2, 'C'), int64, int64, )",), ()),
              ('_unit_column',
               1.216,
               ("(NamedTuple((Tuple((Tuple((int64, int64, Array(int64, 1, 'C'), Array(int64, "
                "2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), )), "
                "Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, 'C'), "
                ")), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, 3, "
                "'C'), )), )), Array(float64, 3, 'C'), Array(float64, 3, 'C'), Array(int64, "
                "1, 'C'), Array(int64, 1, 'C'), none, Array(int64, 1, 'C'), none, none, ), "
                'Factor), none, NamedUniTuple(Tuple((Tuple((int64, int64, Array(int64, 1, '
                "'C'), Array(int64, 2, 'C'), Array(int64, 2, 'C'), Array(float64, 2, 'C'), "
                ")), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(float64, 3, "
                "'C'), )), Tuple((Array(int64, 1, 'C'), Array(float64, 3, 'C'), Array(int64, "
                "3, 'C'), )), )), 3, Condensed), none, int64, Array(float64, 1, 'C'), "
                "Array(float64, 1, 'C'), int64, int64, Array(int64, 1, 'C'), )",),
               ('_clear_blocks', '_apply', '_sweep', '_block_peak')),
              ('_hermite', 0.17, ('(float64, float64, float64, )',), ()),
              ('_contact',
               0.114,
               ('(float64, float64, float64, float64, Omitted(1e-12), Omitted(50), )',),
               ()),
              ('_contacts',
               0.163,
               ("(float64, Array(float64, 1, 'C'), Array(float64, 2, 'C'), Array(float64, 1, "
                "'C'), Array(float64, 1, 'C'), )",),
               ('_contact',)))})
