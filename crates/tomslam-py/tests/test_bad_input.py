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
    lambda t: tomslam.plan(search="astar"),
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


def test_outputs_never_replace_a_device_a_link_or_a_users_file(tmp_path):
    # The command line's output policy (tomslam::output): checked before the mission.
    with pytest.raises(tomslam.TomslamError, match="character device"):
        tomslam.simulate(controller="script:fwd15", mcap="/dev/null")
    mine = tmp_path / "mine.txt"
    mine.write_text("mine")
    link = tmp_path / "link.mcap"
    link.symlink_to(mine)
    with pytest.raises(tomslam.TomslamError, match="symbolic link"):
        tomslam.simulate(controller="script:fwd15", mcap=link)
    assert mine.read_text() == "mine"
    run = tomslam.simulate(controller="script:fwd15")
    out = tmp_path / "out"
    run.save(out)
    assert (out / ".tomslam-manifest").is_file()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(tomslam.TomslamError, match="notes.txt"):
        run.save(out)
    assert (out / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.mcap", "mine.txt", "out"]


def test_repeated_robustness_factors_are_refused(tmp_path):
    with pytest.raises(tomslam.TomslamError, match="given twice"):
        tomslam.robustness("paper", out=tmp_path / "r", runs=1, noise=[1.2, 1.2])
