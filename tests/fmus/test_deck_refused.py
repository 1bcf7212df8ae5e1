"""A deck (``Bridge.girders``) has no bridge FMU: building one is refused with a
message, never a traceback of the FMU build."""
import pytest

from vbi_cosim.core.presets import teesta_deck_bridge


def test_the_bridge_fmu_spec_of_a_deck_is_refused():
    from vbi_cosim.fmus import specs
    with pytest.raises(ValueError, match="Bridge.girders: .* monolithic only"):
        specs.bridge_spec(teesta_deck_bridge(), 2)
