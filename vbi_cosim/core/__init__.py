"""The physics core: parameters, vehicle, bridge (beam, modes, load effects), road,
Newmark, the coupled crossing and its solvers, results.

Numpy and scipy only, no FMI library, and nothing of the rest of ``vbi_cosim``:
this package is exactly what a pythonfmu FMU of ``vbi_cosim.fmus`` packs (its
digest covers exactly these files). Modules import one another relatively."""
