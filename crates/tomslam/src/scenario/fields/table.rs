//! The table of every scenario field, in the order of the file.

use super::field::{Field, Range, field, nonneg, pos};

const NOISE: &str = "a noise level beyond any real robot or sensor";

/// Every field of a scenario file, in the order of the file.
pub const FIELDS: &[Field] = &[
    field(
        "name",
        "",
        Range::Free,
        "not empty",
        "Name shown in reports.",
    ),
    field(
        "world.walls",
        "m",
        Range::Free,
        "at most 10000 walls (`MAX_WALLS`), each `[x1, y1, x2, y2]` finite",
        "Walls as segments; they block the laser's line of sight.",
    ),
    field(
        "world.beacons",
        "m",
        Range::Free,
        "1 to 500 beacons (`MAX_BEACONS`), each `[x, y]` finite",
        "Point beacons, the landmarks the filter maps.",
    ),
    field(
        "world.map",
        "",
        Range::Free,
        "a ROS `map_server` YAML file (PGM or PNG image, `trinary`), relative to the scenario \
         file's folder, or `\"embedded:NAME\"` for an embedded map (`office`); at most \
         4096 × 4096 cells",
        "An occupancy-grid map: its occupied and unknown cells block the laser's line of sight \
         as walls do, and a path may be planned on it (`path.start`, `path.goal`).",
    ),
    field(
        "path.points",
        "m",
        Range::Free,
        "2 to 10000 points (`MAX_PATH_POINTS`), finite, a length over 0 and at most 100 km",
        "The planned path from the start to the destination; `d` is the distance left along it. \
         The robot starts at the first point facing along the first segment, its pose known exactly.",
    ),
    field(
        "path.start",
        "m",
        Range::Free,
        "`[x, y]`, finite; with `path.goal`, `path.robot_radius_m` and `world.map`, instead of \
         `path.points`; in a free cell at least `robot_radius_m` from the occupied and unknown ones",
        "Start of a path planned on the map: the shortest 8-connected route of cells keeping \
         the clearance (A*), smoothed by line-of-sight shortcuts.",
    ),
    field(
        "path.goal",
        "m",
        Range::Free,
        "`[x, y]`, finite, as `path.start`; a free route must join them",
        "Goal of a path planned on the map.",
    ),
    field(
        "path.robot_radius_m",
        "m",
        pos(
            crate::scenario::MAX_PATH_LENGTH_M,
            "the length of a path in metres",
        ),
        "only with `path.start` and `path.goal`, and required there",
        "Radius of the robot: a planned path keeps this clearance from the centres of the \
         occupied and unknown cells.",
    ),
    field(
        "robot.dt_s",
        "s",
        Range::Positive { max: None },
        "`mission.time_limit_s / dt_s` at most 10⁷ (`MAX_INTEGRATION_STEPS`)",
        "Prediction and ground-truth integration period.",
    ),
    field(
        "robot.sigma_v_floor_m_per_s",
        "m/s",
        nonneg(10.0, NOISE),
        "",
        "Floor of the linear-velocity noise standard deviation: `σ_v = floor + k·|v|`.",
    ),
    field(
        "robot.sigma_v_per_speed",
        "",
        nonneg(10.0, NOISE),
        "",
        "Linear-velocity noise standard deviation per unit speed (`k` above).",
    ),
    field(
        "robot.sigma_w_floor_deg_per_s",
        "deg/s",
        nonneg(3600.0, NOISE),
        "",
        "Floor of the angular-velocity noise standard deviation: \
         `σ_ω = floor + k_v·|v| + k_ω·|ω|`.",
    ),
    field(
        "robot.sigma_w_per_speed_deg_per_m",
        "deg/m",
        nonneg(36_000.0, NOISE),
        "",
        "Angular-velocity noise standard deviation per unit linear speed (`k_v` above).",
    ),
    field(
        "robot.sigma_w_per_rate",
        "",
        nonneg(10.0, NOISE),
        "",
        "Angular-velocity noise standard deviation per unit turn rate (`k_ω` above).",
    ),
    field(
        "robot.sigma_v_var_per_speed_m_per_s",
        "m/s",
        nonneg(100.0, NOISE),
        "",
        "Linear-velocity noise variance per unit speed, added to `σ_v²`: the odometry error's \
         variance grows per metre driven, the same at every speed.",
    ),
    field(
        "robot.sigma_w_var_per_speed_deg2_per_s_m",
        "deg²/(s·m)",
        nonneg(1.0e7, NOISE),
        "",
        "Angular-velocity noise variance per unit linear speed, added to `σ_ω²` the same way.",
    ),
    field(
        "robot.steering_gain_per_s",
        "1/s",
        nonneg(
            1000.0,
            "a heading error corrected a thousand times a second",
        ),
        "",
        "Path following while driving: turn-rate gain on the heading error.",
    ),
    field(
        "robot.steering_lookahead_m",
        "m",
        pos(
            crate::scenario::MAX_PATH_LENGTH_M,
            "the length of a path in metres",
        ),
        "",
        "Path following: the lateral offset is corrected over this distance.",
    ),
    field(
        "robot.max_steering_deg_per_s",
        "deg/s",
        nonneg(36_000.0, "a hundred turns a second"),
        "",
        "Path following: the largest steering turn rate.",
    ),
    field(
        "sensor.max_range_m",
        "m",
        pos(crate::scenario::MAX_PATH_LENGTH_M, "the range in metres"),
        "",
        "Maximum range of the laser.",
    ),
    field(
        "sensor.fov_deg",
        "deg",
        pos(360.0, ""),
        "",
        "Field of view, centred on the heading.",
    ),
    field(
        "sensor.period_s",
        "s",
        Range::Positive { max: None },
        "a whole multiple of `robot.dt_s`, at most `mission.time_limit_s`",
        "Time between scans.",
    ),
    field(
        "sensor.sigma_range_m",
        "m",
        pos(
            1000.0,
            "a noise level beyond any real range sensor, in metres",
        ),
        "",
        "Range noise standard deviation.",
    ),
    field(
        "sensor.sigma_bearing_deg",
        "deg",
        pos(360.0, "a full turn"),
        "",
        "Bearing noise standard deviation.",
    ),
    field(
        "sensor.association",
        "",
        Range::Choice(&["known_identity", "nearest_neighbour"]),
        "",
        "Data association: each observation carries the beacon's identity, or gated nearest \
         neighbour on the Mahalanobis distance.",
    ),
    field(
        "sensor.gate_chi2",
        "",
        pos(1.0e6, "a gate that accepts every observation"),
        "checked whatever the association",
        "χ² gate (2 degrees of freedom) of nearest-neighbour association.",
    ),
    field(
        "actions[].name",
        "",
        Range::Free,
        "not empty, unique",
        "Short name of the action, used in scripts, laws and reports (`fwd15`).",
    ),
    field(
        "actions[].kind",
        "",
        Range::Choice(&["forward", "backward", "rotate"]),
        "at least one forward action; 1 to 64 actions (`MAX_ACTIONS`)",
        "Drive towards the destination, back towards the start, or rotate 180° in place.",
    ),
    field(
        "actions[].speed_m_per_s",
        "m/s",
        pos(crate::action::MAX_SPEED_M_PER_S, "a speed in m/s"),
        "forward and backward actions only, and required there",
        "Speed of a drive.",
    ),
    field(
        "actions[].duration_s",
        "s",
        Range::Positive { max: None },
        "forward and backward actions only, and required there; a whole multiple of \
         `robot.dt_s`, at most `mission.time_limit_s`",
        "Duration of a drive.",
    ),
    field(
        "actions[].rate_deg_per_s",
        "deg/s",
        pos(3600.0, "a turn rate in deg/s"),
        "rotations only, and required there; `180 / rate` a whole multiple of `robot.dt_s`",
        "Turn rate of a rotation; it lasts 180 / rate seconds.",
    ),
    field(
        "mission.metric",
        "",
        Range::Choice(&[
            "max_diag_pose_cov",
            "trace_pose_cov",
            "max_diag_full_cov",
            "det_pose_cov",
        ]),
        "",
        "The error bound `p` (Remark 2.1): the largest diagonal entry of `P_rr`, its trace, \
         the largest diagonal entry of `P`, or `det P_rr`.",
    ),
    field(
        "mission.delta",
        "metric's unit (m² for the default)",
        pos(crate::scenario::MAX_DELTA, "the largest p tomslam fits"),
        "",
        "The bound `δ` on `p`.",
    ),
    field(
        "mission.time_limit_s",
        "s",
        Range::Positive { max: None },
        "",
        "Simulated-time limit; reaching it is a failure.",
    ),
    field(
        "mission.distance",
        "",
        Range::Choice(&["commanded", "estimated"]),
        "",
        "Where `d_k` comes from: the commanded travel (eq. 11, the paper's choice) or the \
         filter's pose projected onto the path.",
    ),
    field(
        "mission.waypoints",
        "m",
        Range::Free,
        "at most 1000 (`MAX_WAYPOINTS`), each `[x, y]` finite and within 0.05 m of the path \
         (`WAYPOINT_TOLERANCE_M`), more than 0.05 m along the path from the start, from the \
         waypoint before it and from the path's end, in the order the path passes them",
        "Stops on the path before its end: the mission drives one leg to each in turn, then a \
         last leg to the path's end; each leg is a minimal-time problem with its own `d0` (its \
         length), `p` and the map carried over.",
    ),
    field(
        "collect.seeds_per_pair",
        "",
        Range::Count { min: 1, max: 1000 },
        "forward × backward actions × `seeds_per_pair` × `steps_per_run` at most 10⁷ \
         (`MAX_COLLECT_TRANSITIONS`)",
        "Noise seeds per (forward, backward) action pair of the collection protocol.",
    ),
    field(
        "collect.steps_per_run",
        "",
        Range::Count {
            min: 2,
            max: 100_000,
        },
        "",
        "Decision steps per collection run.",
    ),
    field(
        "collect.upper_factor",
        "× δ",
        pos(100.0, "a hundred times δ"),
        "",
        "A collection run rotates back once `p > upper_factor·δ`.",
    ),
    field(
        "collect.lower_factor",
        "× δ",
        Range::Positive { max: None },
        "below `collect.upper_factor`",
        "A collection run rotates forward again once `p < lower_factor·δ`.",
    ),
    field(
        "collect.boost_fractions",
        "× δ",
        Range::Fraction { closed: false },
        "each entry",
        "Boost levels, one per seed of a pair (cycled): forward legs drive the fastest forward \
         action until `p` reaches the level.",
    ),
    field(
        "filter.jacobians",
        "",
        Range::Choice(&["standard", "first_estimates", "ideal"]),
        "",
        "Where the EKF evaluates its Jacobians: at the latest estimate, at first estimates \
         (FEJ-EKF), or at the true state (a simulation-only reference).",
    ),
    field(
        "filter.backend",
        "",
        Range::Choice(&["ekf", "smoother"]),
        "`smoother` only with `sensor.association = \"known_identity\"`",
        "The SLAM back end: the EKF with the Jacobians above, or a smoother over keyframe \
         poses and landmarks, relinearised as it goes (`filter.jacobians` then only sets \
         how the planner predicts from the smoother's estimate).",
    ),
    field(
        "filter.fuse_min_travel_m",
        "m",
        nonneg(1000.0, "a beacon fused again only after a kilometre"),
        "",
        "The viewpoint gate: an observation of a beacon is fused only if the robot has driven \
         this far (odometry) since the filter last fused one of it; 0 fuses every observation.",
    ),
    field(
        "filter.fuse_min_turn_deg",
        "deg",
        nonneg(360.0, "a full turn"),
        "above 0 only with `filter.fuse_min_travel_m` above 0",
        "The gate's turn rule: a beacon is also fused again once the robot has turned this \
         much (odometry `Σ|ω|·dt`) since it was last fused; 0: turning never re-admits one.",
    ),
    field(
        "fit.w0_quantile",
        "",
        Range::Fraction { closed: true },
        "",
        "The model-error bound of each action as this quantile of its `|residual|` (0: the \
         paper's `w_i0 = 0`); with `bound = \"forward_margin\"` or `\"forward_proportional\"` \
         the quantile of the forward actions' upward errors relative to `p`.",
    ),
    field(
        "fit.weighting",
        "",
        Range::Choice(&["uniform", "relative"]),
        "",
        "Least squares on the increments (the paper's regression), or each residual divided \
         by `p_k`.",
    ),
    field(
        "fit.floor",
        "",
        Range::Choice(&["paper", "continuous"]),
        "",
        "The power laws' rule at the floor 0.0005: `p` below it maps to it (the paper's), or \
         below it an action acts as from it.",
    ),
    field(
        "fit.bound",
        "",
        Range::Choice(&["constant", "forward_proportional", "forward_margin"]),
        "",
        "The shape of the model-error bound: `|w| ≤ w_i0` (eq. 10), `w ≤ w_i1·p` for the \
         forward actions, or no model error but each forward action admissible only where \
         `f(p) + m_i·p ≤ δ`.",
    ),
];
