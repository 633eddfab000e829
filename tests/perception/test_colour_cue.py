import numpy as np
import pytest

from delta_bt.perception.colour_cue import colour_share, prompt_colours, prompt_pixels
from delta_bt.perception.sim_open_vocab import COLOUR_WEIGHT, SimOpenVocabSegmenter
from delta_bt.world.liquids import load_color_table

COLOURS = load_color_table().colors


def test_a_prompts_colour_words_are_the_hues_it_names_clear_is_not_a_hue():
    (red,) = prompt_colours("red_cup", COLOURS)
    # red (0.85, 0.10, 0.10): chromaticity (0.81, 0.095, 0.095) less grey, normalised
    np.testing.assert_allclose(red, np.array([2, -1, -1]) / np.sqrt(6), atol=1e-9)
    assert len(prompt_colours("the blue beaker", COLOURS)) == 1
    assert prompt_colours("cola_bottle", COLOURS) == [] and prompt_colours("clear_bottle", COLOURS) == []
    assert prompt_colours("reddish_cup", COLOURS) == []  # whole words only


def test_a_pixel_shows_a_hue_when_saturated_bright_enough_and_within_the_angle():
    (red,) = prompt_colours("red", COLOURS)
    image = np.array([[[200, 40, 40], [120, 120, 125], [20, 5, 5], [200, 120, 40]]], np.uint8)
    # dyed red; grey glass; too dark to tell (sum 30 < 60); orange: 30 degrees from red's hue
    for column, shows in enumerate((1.0, 0.0, 0.0, 0.0)):
        mask = np.zeros((1, 4), bool)
        mask[0, column] = True
        assert colour_share(image, mask, red) == shows
    assert colour_share(image, np.ones((1, 4), bool), red) == 0.25
    assert colour_share(image, np.zeros((1, 4), bool), red) == 0.0


def _proposals():
    image = np.full((40, 60, 3), 120, np.uint8)
    left, right, far = (np.zeros((40, 60), bool) for _ in range(3))
    left[5:35, 1:16], right[5:35, 20:35], far[5:35, 40:55] = True, True, True
    image[20:35, 20:35] = (180, 30, 30)  # the lower half of the right one shows red liquid: 225 px
    image[5:35, 40:55] = (180, 30, 30)
    return image, left, right, far


def test_the_prompts_colour_re_ranks_accepted_proposals_only():
    segmenter = SimOpenVocabSegmenter()
    image, left, right, far = _proposals()
    limit = segmenter.proposals.max_cost
    lower = right.copy()
    lower[5:20] = False  # the same glass's liquid part alone: as much red as the whole, no bonus
    ranked = [(0.20, left), (0.25, right), (0.30, lower), (limit + 0.1, far)]
    out = segmenter._by_colour(prompt_pixels(image, "red_cup", COLOURS), ranked)
    assert [c[1] is m for c, m in zip(out, (right, lower, left, far))] == [True] * 4
    assert [c[0] for c in out[:3]] == pytest.approx([0.25, 0.30, 0.20 + COLOUR_WEIGHT])
    assert out[3][0] == limit + 0.1  # a misfit stays behind, however red
    assert segmenter._by_colour(prompt_pixels(image, "cup", COLOURS), ranked) is ranked  # no colour word
    grey = np.full_like(image, 120)
    # nothing shows it: by shape alone
    assert segmenter._by_colour(prompt_pixels(grey, "red_cup", COLOURS), ranked) is ranked


def test_an_opaque_body_shows_its_hue_at_its_chroma_in_light_and_shade_not_a_paler_surface():
    from delta_bt.perception.colour_cue import body_pixels

    orange = (0.95, 0.55, 0.10)  # the juice bottle's body
    image = np.array([[[242, 140, 26], [121, 70, 13],  # lit and shaded: the same chromaticity
                       [191, 153, 115],  # the shelf's wood: the same hue, a third of the chroma
                       [128, 128, 128], [20, 12, 2]]], np.uint8)  # grey; too dark to tell
    assert body_pixels(image, orange).tolist() == [[True, True, False, False, False]]
    assert body_pixels(image, (0.95, 0.95, 0.95)) is None  # a white body has no hue to find it by
