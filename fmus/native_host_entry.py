# vbi-cosim link_libpython: promote libpython for a native host
def _vbi_native_host(library, site_dirs):
    """Put the ``Py*`` symbols of the loaded libpython in the global scope and the
    building Python's site folders on ``sys.path``, when a native host loaded
    this FMU (``fmus.native_host.link_libpython`` puts this file at the top of a
    linked FMU's entry script, followed by a call with the building Python's
    library path and site folders). Uses only builtin and pure-Python modules
    until libpython is in the global scope; does nothing in a Python host."""
    import os, sys
    try:
        import _ctypes  # an extension module: needs the Py* symbols in the global scope
        return
    except ImportError as error:
        if "undefined symbol" not in str(error):
            raise
    # A native host loaded the FMU's binary with RTLD_LOCAL, which brought libpython
    # in through the binary's DT_NEEDED entry, but extension modules resolve Py*
    # only in the global scope. dlopen of the loaded library with RTLD_GLOBAL
    # promotes it (the same file: no second copy); the import machinery is the
    # dlopen available here. It then fails for want of a PyInit function, as
    # expected.
    import importlib.machinery, importlib.util
    try:     # the libpython the linker loaded (LD_LIBRARY_PATH may have chosen another)
        with open("/proc/self/maps") as maps:
            for line in maps:
                path = line.split(maxsplit=5)[-1].strip()
                if os.path.basename(path) == os.path.basename(library):
                    library = path
                    break
    except OSError:
        pass
    flags = sys.getdlopenflags()
    sys.setdlopenflags(os.RTLD_NOW | os.RTLD_GLOBAL)
    try:
        loader = importlib.machinery.ExtensionFileLoader("_vbi_libpython", library)
        loader.create_module(importlib.util.spec_from_file_location(
            "_vbi_libpython", library, loader=loader))
    except ImportError:
        pass
    finally:
        sys.setdlopenflags(flags)
    # the interpreter of a native host finds its prefix from the compiled-in value,
    # not from a virtual environment: add the building Python's site folders
    # (numpy, scipy) behind its own
    import site
    for folder in site_dirs:
        if folder not in sys.path and os.path.isdir(folder):
            site.addsitedir(folder)
