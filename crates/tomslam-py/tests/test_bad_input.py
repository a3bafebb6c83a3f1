"""Bad input of every kind raises a tomslam error (or a TypeError for a wrong Python type),
never a panic: pyo3's PanicException is not an Exception, so it would escape these checks."""

import pytest
import tomslam

CORRIDOR = tomslam.Scenario.embedded("corridor")


def bad_law_file(tmp_path):
    f = tmp_path / "control_law.csv"
    f.write_text("heading,p,d,action,value\ntoward_goal,0.001,x,fwd5,1\n")
    return "law:%s" % f


CASES = [
    lambda t: tomslam.Scenario.from_dict({"actions": []}),
    lambda t: tomslam.Scenario.from_dict({"mission": {"time_limit_s": 1e30}}),
    lambda t: tomslam.Scenario.from_dict({"world": {"walls": [[0, 0, 1]]}}),
    lambda t: tomslam.Scenario.from_dict({"path": {"points": [[0, 0]]}}),
    lambda t: tomslam.Scenario.from_dict({"sensor": None}),
    lambda t: tomslam.Scenario.from_dict([1, 2]),
    lambda t: CORRIDOR.with_changes({"mission.delta": float("inf")}),
    lambda t: tomslam.simulate(controller=bad_law_file(t)),
    lambda t: tomslam.simulate(controller="planner:abc"),
    lambda t: tomslam.simulate(controller="script:"),
    lambda t: tomslam.fit({}),
    lambda t: tomslam.fit({"action": ["fwd5"] * 3, "p_k": ["a", "b", "c"], "p_k1": [1, 2, 3]}),
    lambda t: tomslam.fit(t / "missing.csv"),
    lambda t: tomslam.fit({"action": ["fwd5"]*4, "p_k": [0.001]*4, "p_k1": [0.002]*4}),
    lambda t: tomslam.fit({"action": ["fwd5"]*4, "p_k": [0.001]*4, "p_k1": [0.002]*4}, p_floor=0.0),
    lambda t: tomslam.solve(n_p=10**9),
    lambda t: tomslam.solve(n_p=1),
    lambda t: tomslam.solve(delta=float("nan")),
    lambda t: tomslam.solve(d0=-1.0),
    lambda t: tomslam.solve(t / "missing.json"),
    lambda t: tomslam.Model.from_json('{"actions": [{"action": 1}]}'),
    lambda t: tomslam.plan(budget=0, runs=1),
    lambda t: tomslam.plan(map="atlas"),
    lambda t: tomslam.reproduce(out=t / "r", runs=0),
    lambda t: tomslam.solve("paper", n_p=50).lookup(0.0, 1.0, heading="sideways"),
    lambda t: tomslam.Model.paper().next_p("teleport", 0.001),
]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_bad_input_raises_our_error(case, tmp_path):
    with pytest.raises(tomslam.TomslamError) as e:
        CASES[case](tmp_path)
    assert str(e.value)


def test_wrong_python_types_raise_type_errors():
    with pytest.raises(TypeError):
        tomslam.solve(3.5)
    with pytest.raises(TypeError):
        tomslam.fit(12)
    with pytest.raises(OverflowError):
        tomslam.simulate(seed=-1)
