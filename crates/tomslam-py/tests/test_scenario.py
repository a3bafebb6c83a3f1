"""Scenarios: constructors, round trips, editing, and errors that name the field."""

import pickle

import pytest
import tomslam


def corridor():
    return tomslam.Scenario.embedded("corridor")


def test_embedded_corridor_and_show():
    s = corridor()
    assert "corridor" in tomslam.Scenario.embedded_names()
    assert s.name == "corridor"
    assert s.beacon_count == 21
    assert s.d0_m == pytest.approx(26.0)
    assert s.delta == 0.015
    assert "fwd15" in s.action_names
    assert repr(s).startswith('<tomslam.Scenario "corridor": 21 beacons, 9 actions')
    assert str(s) == s.to_toml()


def test_embedded_office_on_its_embedded_map():
    s = tomslam.Scenario.embedded("office")
    assert "office" in tomslam.Scenario.embedded_names()
    assert s.name == "office"
    assert s.beacon_count == 29
    assert s.delta == 0.1
    assert s.d0_m == pytest.approx(49.858, abs=1e-3)
    # The text names the embedded map, so it reads back anywhere, with no file on disk.
    assert 'map = "embedded:office"' in s.to_toml()
    assert tomslam.Scenario.from_toml(s.to_toml()) == s


def test_round_trips_give_equal_scenarios(tmp_path):
    s = corridor()
    assert tomslam.Scenario.from_toml(s.to_toml()) == s
    assert tomslam.Scenario.from_dict(s.to_dict()) == s
    f = tmp_path / "s.toml"
    f.write_text(s.to_toml())
    assert tomslam.Scenario.from_file(f) == s
    assert tomslam.Scenario.from_file(str(f)) == s
    assert pickle.loads(pickle.dumps(s)) == s
    # Omitted fields take the corridor's values.
    assert tomslam.Scenario.from_dict({}) == s


def test_with_changes_nested_and_dotted():
    s = corridor()
    a = s.with_changes({"sensor": {"fov_deg": 170}})
    b = s.with_changes({"sensor.fov_deg": 170})
    assert a == b != s
    assert a.to_dict()["sensor"]["fov_deg"] == 170
    # The other sensor fields are kept, and the original is unchanged.
    assert a.to_dict()["sensor"]["max_range_m"] == s.to_dict()["sensor"]["max_range_m"]
    assert s.to_dict()["sensor"]["fov_deg"] == 180
    assert s.with_changes({"mission": {"delta": 0.02}}).delta == 0.02


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"sensor": {"fov_deg": 400}}, "sensor.fov_deg"),
        ({"sensor": {"fov_deg": float("nan")}}, "sensor.fov_deg"),
        ({"sensor.period_s": -1.0}, "sensor.period_s"),
        ({"sensor": {"fov_degs": 170}}, "sensor.fov_degs"),
        ({"sensor": {"fov_deg": "wide"}}, "sensor.fov_deg"),
        ({"robot": {"dt_s": 0.0}}, "robot.dt_s"),
    ],
)
def test_bad_values_raise_scenario_error_naming_the_field(changes, field):
    with pytest.raises(tomslam.ScenarioError) as e:
        corridor().with_changes(changes)
    assert isinstance(e.value, tomslam.TomslamError)
    assert e.value.field == field
    assert field.split(".")[-1] in str(e.value)


def test_bad_action_names_its_index():
    d = corridor().to_dict()
    d["actions"][2]["speed_m_per_s"] = -0.1
    with pytest.raises(tomslam.ScenarioError) as e:
        tomslam.Scenario.from_dict(d)
    assert e.value.field == "actions[2].speed_m_per_s"


def test_bad_toml_unknown_name_and_missing_file(tmp_path):
    with pytest.raises(tomslam.ScenarioError, match="fov_deg"):
        tomslam.Scenario.from_toml("[sensor]\nfov_deg = 400\n")
    with pytest.raises(tomslam.ScenarioError, match="invalid scenario TOML"):
        tomslam.Scenario.from_toml("[sensor\n")
    with pytest.raises(tomslam.ScenarioError, match="corridor"):
        tomslam.Scenario.embedded("nope")
    with pytest.raises(tomslam.ScenarioError, match="cannot read"):
        tomslam.Scenario.from_file(tmp_path / "missing.toml")
