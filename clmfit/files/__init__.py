"""Generic file helpers that know no clmfit class: the base layer of every file format.

- :mod:`~clmfit.files.atomic`: atomic writes (a temporary beside the target, then a rename), the
  ``-`` for standard output, batches of outputs written together;
- :mod:`~clmfit.files.text`: bounded reading of text and JSON files;
- :mod:`~clmfit.files.csvtext`: comment headers, data lines and numbers of clmfit's CSVs;
- :mod:`~clmfit.files.json_params`: the numeric fields of JSON parameter files;
- :mod:`~clmfit.files.units`: frequency and displacement units of FE exports;
- :mod:`~clmfit.files.formats`: the registry of file formats. The formats themselves live in
  :mod:`clmfit.io` (each imports its class); a class saves and loads itself by asking the
  registry for its format by name, which imports the format module on first use.
"""
