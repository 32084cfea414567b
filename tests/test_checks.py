"""The package's one seed convention and its one significance-level check (``checks``)."""

import numpy as np
import pytest

from discrete_actions.checks import DiscreteActionsError, check_alpha, check_random_state


@pytest.mark.parametrize("seed", [0, 7, np.int64(3), np.random.SeedSequence([0, 2])])
def test_a_seed_gives_numpys_own_stream(seed):
    # Bit-identical to np.random.default_rng, so every stream the package drew before still is.
    expected = np.random.default_rng(seed).random(5)
    assert np.array_equal(check_random_state(seed).random(5), expected)


def test_a_generator_passes_through_so_one_stream_can_be_threaded():
    rng = np.random.default_rng(1)
    assert check_random_state(rng) is rng


@pytest.mark.parametrize("seed", [-1, True, 1.5, "0", None, np.random.RandomState(0)])
def test_anything_else_is_a_clear_error(seed):
    with pytest.raises(DiscreteActionsError, match="trial seed must be"):
        check_random_state(seed, "trial seed")


@pytest.mark.parametrize("alpha", [0.0, 1.0, -0.1, float("nan"), "a"])
def test_alpha_is_a_level_in_the_open_unit_interval(alpha):
    with pytest.raises(DiscreteActionsError, match="experience_alpha must be"):
        check_alpha(alpha, "experience_alpha")
    assert check_alpha(0.05) == 0.05
