"""The batched Monte Carlo over road roughness: many realisations of one scenario
in one march (``runs``), over the shared step operators (``operators``) and the
column-block march (``march``); ``seeds`` runs the realisations of given seeds.

The numbers are those of ``vbi_cosim.core.monolithic.simulate_vbi`` run one
realisation at a time, to round-off (tests/equivalence bounds it)."""
from .runs import (Maxima, simulate_maxima, simulate_maxima_and_series, simulate_results,
                   simulate_series)
from .seeds import simulate_seeds

__all__ = ["Maxima", "simulate_maxima", "simulate_maxima_and_series", "simulate_results",
           "simulate_seeds", "simulate_series"]
