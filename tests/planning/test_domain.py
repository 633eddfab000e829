import pytest

from delta_bt.errors import DomainError
from delta_bt.planning.domain import PAPER_NAMES, load_domain


def test_the_ten_primitive_actions(domain):
    assert {s.paper_name for s in domain.actions.values()} == {
        "LookForAt", "LookFor", "Pick", "Pour", "PlaceBack", "Place", "PlaceBetween", "PlaceInFront", "Face",
        "InitPose"}
    assert set(PAPER_NAMES) == set(domain.actions)
    assert domain.action("PlaceInFront").signature == "PlaceInFront(o: item, r: item)"
    assert domain.action("place_in_front") is domain.action("PlaceInFront")
    assert domain.action("InitPose").given == ()


def test_robot_state_predicates(domain):
    # camera facing, object held, saved objects, joint configuration suitability
    assert {"facing", "holding", "handempty", "saved", "arm-ready"} <= set(domain.predicates)


def test_state_bound_parameters_bind_from_the_state(domain):
    pick = domain.action("pick")
    state = frozenset({("at", "cola", "shelf"), ("facing", "shelf")})
    binding, missing = pick.bind(("cola",), state)
    assert binding == {"?o": "cola", "?cur-loc": "shelf"} and missing == []
    binding, missing = pick.bind(("mug",), state)
    assert missing == [("at", "mug", "?cur-loc")]


def test_bad_domain_files(tmp_path):
    with pytest.raises(DomainError, match="cannot read the domain"):
        load_domain(tmp_path / "none.pddl")
    broken = tmp_path / "broken.pddl"
    broken.write_text("(define (domain x) (:requirements :strips) (:action a :parameters ()")
    with pytest.raises(DomainError, match=r"broken.pddl: invalid PDDL domain"):
        load_domain(broken)
    negative = tmp_path / "negative.pddl"
    negative.write_text("(define (domain x) (:requirements :strips :negative-preconditions) (:predicates (p))"
                        " (:action a :parameters () :precondition (not (p)) :effect (p)))")
    with pytest.raises(DomainError, match="negative preconditions are not supported"):
        load_domain(negative)
