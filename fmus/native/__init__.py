"""Native FMI 2.0 and 3.0 FMUs of the VBI models: a generic C kernel plus data.

The C sources in ``sources/`` know no vehicle or bridge equations; the Python
core computes what defines each model at build time and :mod:`.build` writes it
into the FMU's ``resources/vbi_native.dat`` (see ``sources/vbi_model.h``).
"""
