"""The costmap, AMCL and move_base configuration says what the paper's set-up needs."""
import math
import pathlib

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cfg(name):
    return yaml.safe_load((ROOT / "config" / name).read_text())


def test_common_costmap_resolution_footprint_and_layers():
    c = cfg("costmap.yaml")
    assert c["resolution"] == 0.05
    xs = [p[0] for p in c["footprint"]]
    ys = [p[1] for p in c["footprint"]]
    assert math.isclose(max(xs) - min(xs), 0.60) and math.isclose(max(ys) - min(ys), 0.50)
    assert math.isclose(max(xs), -min(xs)) and math.isclose(max(ys), -min(ys))  # centred
    obs = c["obstacle_layer"]
    src = obs["observation_sources"].split()
    assert any(obs[s]["topic"] == "/scan" and obs[s]["data_type"] == "LaserScan" for s in src)
    assert 0.15 < obs["obstacle_range"] <= obs["raytrace_range"] <= 12.0  # RPLIDAR A1 span


def test_inflation_consistent_with_r_safe_and_footprint():
    c = cfg("costmap.yaml")
    r_safe = cfg("improved_astar.yaml")["ImprovedAStarPlanner"]["r_safe"]
    inscribed = cfg("improved_astar.yaml")["ImprovedAStarPlanner"]["inscribed_radius"]
    circumscribed = max(math.hypot(x, y) for x, y in c["footprint"])
    infl = c["inflation_layer"]["inflation_radius"]
    assert infl >= r_safe and infl >= circumscribed
    # the A*'s hard constraint is the footprint's inscribed radius plus a margin (0.05 m to
    # every surface and a cell's spread), and inside r_safe, where the eq. 6 penalty works
    footprint_inscribed = min(max(abs(p[1]) for p in c["footprint"]), max(abs(p[0]) for p in c["footprint"]))
    assert footprint_inscribed <= inscribed < r_safe


def test_costmaps_frames_and_layers():
    g = cfg("global_costmap.yaml")["global_costmap"]
    loc = cfg("local_costmap.yaml")["local_costmap"]
    assert g["global_frame"] == "map" and loc["global_frame"] == "odom"
    assert g["robot_base_frame"] == loc["robot_base_frame"] == "base_link"
    assert [p["name"] for p in g["plugins"]] == ["static_layer", "obstacle_layer", "inflation_layer"]
    assert loc["rolling_window"] is True
    assert [p["name"] for p in loc["plugins"]] == ["obstacle_layer", "inflation_layer"]


def test_amcl_differential_rplidar_a1():
    a = cfg("amcl.yaml")
    assert a["odom_model_type"] == "diff-corrected"
    assert a["laser_min_range"] == 0.15 and a["laser_max_range"] == 12.0
    assert (a["global_frame_id"], a["odom_frame_id"], a["base_frame_id"]) == ("map", "odom", "base_link")
    assert a["min_particles"] < a["max_particles"]


def test_move_base_uses_both_plugins_and_replans_on_local_failure():
    m = cfg("move_base.yaml")
    assert m["base_global_planner"] == "orchard_plugins/ImprovedAStarPlanner"
    assert m["base_local_planner"] == "orchard_plugins/ImprovedDWAPlanner"
    assert m["controller_frequency"] == 10.0
    dwa = cfg("improved_dwa.yaml")["ImprovedDWAPlanner"]
    assert math.isclose(dwa["controller_period"], 1.0 / m["controller_frequency"])


def test_plugin_description_files_match_package_exports():
    import xml.etree.ElementTree as ET
    pkg = ET.parse(ROOT / "package.xml").getroot()
    exports = {e.get("plugin").replace("${prefix}/", "") for e in pkg.find("export")}
    assert exports == {"orchard_plugins_global.xml", "orchard_plugins_local.xml", "orchard_plugins_mbf.xml"}
    classes = {}
    for f in exports:
        root = ET.parse(ROOT / f).getroot()
        for c in root.iter("class"):
            classes.setdefault(c.get("name"), set()).add(c.get("base_class_type"))
    assert classes == {
        "orchard_plugins/ImprovedAStarPlanner": {"nav_core::BaseGlobalPlanner", "mbf_costmap_core::CostmapPlanner"},
        "orchard_plugins/ImprovedDWAPlanner": {"nav_core::BaseLocalPlanner", "mbf_costmap_core::CostmapController"},
    }
