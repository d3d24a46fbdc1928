//! Integration tests of hpl-playground: energy against hand computation, the planner against
//! brute force, the map's edge (one rule for simulator and planner), feedback as outcomes,
//! rendering scale, the world files, map validation and the shipped maps.

use hpl_core::motion::{self, Pose, Segment};
use hpl_core::{EnergyRule, Program, RobotProfile, Symbol};
use hpl_playground::map::{Ground, MapError};
use hpl_playground::planner::{Objective, PlanError, Planner};
use hpl_playground::sim::{SENSOR_AHEAD_CM, SENSOR_SIDE_CM, SimError, Simulator, Verdict};
use hpl_playground::{Map, Outcome, StartPose, render, world};

fn defaults() -> (RobotProfile, EnergyRule) {
    (RobotProfile::default(), EnergyRule::default())
}

fn uniform(name: &str, background: f64) -> Map {
    Map::from_toml_str(&format!(
        "name = \"{name}\"\nsize_cm = [80.0, 80.0]\nbackground = {background}\nstart = {{ x = 30.0, y = 40.0, theta_deg = 0.0 }}\n"
    ))
    .unwrap()
}

fn program(text: &str) -> Vec<Symbol> {
    Program::parse(text).unwrap().symbols
}

#[test]
fn black_ground_costs_what_the_rule_predicts() {
    let (profile, rule) = defaults();
    let white = uniform("white", 0.0);
    let black = uniform("black", 1.0);
    for text in [
        "up",
        "rotate_left",
        "forward_right",
        "up up down rotate_right",
    ] {
        let p = program(text);
        let start = white.start_pose();
        let w = hpl_playground::simulate(&white, &p, start, &profile, &rule).unwrap();
        let b = hpl_playground::simulate(&black, &p, start, &profile, &rule).unwrap();
        // By hand: readings 938 (white) and 77 (black), darkness 0 and 16, so a tick costs
        // travel·16 on white and travel·16·(1 + dark_extra) on black.
        let raw: i64 = motion::segments(&p, &profile)
            .iter()
            .map(|s| {
                let travel = i64::from((s.left.abs() + s.right.abs()) / 16);
                i64::from(s.ticks) * travel * 16
            })
            .sum();
        let cpe = i64::from(rule.cost_per_energy);
        let extra = 1 + i64::from(rule.dark_extra);
        assert_eq!(i64::from(w.energy_used), raw / cpe, "{text}");
        assert_eq!(i64::from(b.energy_used), raw * extra / cpe, "{text}");
        assert_eq!(w.energy_left, i32::from(rule.capacity) - w.energy_used);
    }
    // The figures of the energy module's notes: an 11 cm step is about 1 030 on white and
    // 4 100 on black.
    let up = hpl_playground::simulate(&white, &[Symbol::Up], white.start_pose(), &profile, &rule)
        .unwrap();
    assert_eq!(up.energy_used, 1031);
    let up = hpl_playground::simulate(&black, &[Symbol::Up], black.start_pose(), &profile, &rule)
        .unwrap();
    assert_eq!(up.energy_used, 4125); // 165 ticks · 25 · 64 / 64, not 4 · 1031
}

#[test]
fn a_half_black_map_charges_the_ticks_whose_sensors_are_on_black() {
    let (profile, rule) = defaults();
    // Black from x = 20 cm on; the robot starts at x = 5, facing +x.
    let map = Map::from_toml_str(
        r#"
name = "half"
size_cm = [60.0, 30.0]
start = { x = 5.0, y = 15.0, theta_deg = 0.0 }
decorations = [{ shape = "rect", x = 20.0, y = 0.0, w = 40.0, h = 30.0, darkness = 1.0 }]
"#,
    )
    .unwrap();
    let res = hpl_playground::simulate(
        &map,
        &[Symbol::Up, Symbol::Up],
        map.start_pose(),
        &profile,
        &rule,
    )
    .unwrap();
    // By hand, tick by tick with `advance`: the sensors are on black when their x ≥ 20 cm.
    let seg = motion::segment_for(Symbol::Up, &profile);
    let one = Segment { ticks: 1, ..seg };
    let mut pose = map.start_pose();
    let mut raw = 0i64;
    let travel = i64::from((seg.left.abs() + seg.right.abs()) / 16);
    for _ in 0..2 * seg.ticks {
        let (x, _) = pose.point_in_frame(SENSOR_AHEAD_CM, SENSOR_SIDE_CM);
        let darkness = if x >= 20.0 { 16 } else { 0 };
        raw += travel * (16 + i64::from(rule.dark_extra) * darkness);
        pose = motion::advance(pose, one, &profile);
    }
    assert_eq!(i64::from(res.energy_used), raw / 64);
    assert!(res.energy_used > 2 * 1031 && res.energy_used < 2 * 4125);
    // Energy over time never rises and ends at the total.
    let e: Vec<i32> = res.trajectory.iter().map(|t| t.energy_left).collect();
    assert!(e.windows(2).all(|w| w[1] <= w[0]));
    assert_eq!(*e.last().unwrap(), res.energy_left);
}

#[test]
fn the_robot_stops_when_the_energy_runs_out_or_it_leaves_the_map() {
    let (profile, rule) = defaults();
    let black = Map::from_toml_str(
        "name = \"b\"\nsize_cm = [200.0, 30.0]\nbackground = 1.0\nstart = { x = 5.0, y = 15.0 }\n",
    )
    .unwrap();
    let p = vec![Symbol::Up; 6];
    let res = hpl_playground::simulate(&black, &p, black.start_pose(), &profile, &rule).unwrap();
    assert_eq!(res.verdict, Verdict::OutOfEnergy);
    assert_eq!(res.energy_left, 0);
    assert_eq!(res.steps.len(), 4); // 3 steps of 4125, the fourth runs dry
    assert!(!res.steps[3].completed);
    let line = Map::builtin("line").unwrap();
    let res = hpl_playground::simulate(
        &line,
        &program("rotate_right up up up up"),
        line.start_pose(),
        &profile,
        &rule,
    )
    .unwrap();
    // Diagonal steps of 7.78 cm down from y = 16.5, facing −45°: the body's lowest point (the
    // right shoulder, 8.0 cm below the centre in that heading) crosses y = 0 during the third
    // symbol, while the centre is still about 8 cm above the edge.
    assert_eq!(res.verdict, Verdict::LeftMap);
    assert_eq!(res.steps.len(), 3);
    assert!(!res.steps[2].completed);
    assert!(res.pose.y > 7.9 && res.pose.y < 7.997, "{:?}", res.pose);
}

#[test]
fn the_line_map_visits_in_order_and_serialises_to_the_cli_shape() {
    let (profile, rule) = defaults();
    let map = Map::builtin("line").unwrap();
    let sim = Simulator::new(&map, &profile, &rule).unwrap();
    let res = sim
        .run(
            &program("up up rotate_left rotate_right up"),
            map.start_pose(),
            Some("bridge"),
        )
        .unwrap();
    assert_eq!(res.visited, ["tree", "well", "bridge"]);
    assert_eq!(res.reached.as_deref(), Some("bridge"));
    assert_eq!(res.verdict, Verdict::ReachedTarget);
    let json = serde_json::to_value(&res).unwrap();
    for k in [
        "pose",
        "energy_used",
        "energy_left",
        "visited",
        "reached",
        "verdict",
    ] {
        assert!(json.get(k).is_some(), "{k}");
    }
    assert!((json["pose"]["x"].as_f64().unwrap() - 44.0).abs() < 0.1);
    assert!(json["pose"]["theta_deg"].as_f64().unwrap().abs() < 0.5);
    assert_eq!(json["verdict"], "reached_target");
    assert_eq!(json["reached"], "bridge");
    assert!(json.get("trajectory").is_none());
    let elsewhere = sim
        .run(&program("up"), map.start_pose(), Some("bridge"))
        .unwrap();
    assert_eq!(elsewhere.verdict, Verdict::FinishedElsewhere);
    assert_eq!(elsewhere.reached.as_deref(), Some("tree"));
    assert!(sim.run(&[], map.start_pose(), Some("nowhere")).is_err());
    // The map summary for `hpl map show --json`.
    let s = serde_json::to_value(map.summary()).unwrap();
    assert_eq!(s["name"], "line");
    assert_eq!(s["size_cm"], serde_json::json!([88.0, 33.0]));
    assert_eq!(
        s["locations"][0],
        serde_json::json!({"name": "home", "x": 11.0, "y": 16.5})
    );
    assert_eq!(
        s["start"],
        serde_json::json!({"x": 11.0, "y": 16.5, "theta_deg": 0.0})
    );
}

/// Every program of up to `n` symbols.
fn all_programs(n: usize) -> Vec<Vec<Symbol>> {
    let mut out = vec![vec![]];
    let mut layer = vec![vec![]];
    for _ in 0..n {
        let mut next = Vec::new();
        for p in &layer {
            for s in Symbol::ALL {
                let mut q: Vec<Symbol> = p.clone();
                q.push(s);
                next.push(q);
            }
        }
        out.extend(next.iter().cloned());
        layer = next;
    }
    out
}

#[test]
fn the_planner_matches_brute_force_on_the_grid() {
    let (profile, rule) = defaults();
    let map = Map::builtin("grid").unwrap();
    let sim = Simulator::new(&map, &profile, &rule).unwrap();
    let planner = Planner::new(sim.clone());
    let start = map.start_pose();
    const N: usize = 5;
    // Brute force: per location, the least energy and the fewest symbols of the programs of up
    // to N symbols that end on it.
    let mut least: std::collections::HashMap<String, (i32, usize)> = Default::default();
    let mut fewest: std::collections::HashMap<String, usize> = Default::default();
    for p in all_programs(N) {
        let res = sim.run(&p, start, None).unwrap();
        if let (Verdict::ReachedTarget, Some(loc)) = (res.verdict, res.reached) {
            let e = least.entry(loc.clone()).or_insert((i32::MAX, 0));
            if (res.energy_used, p.len()) < *e {
                *e = (res.energy_used, p.len());
            }
            let f = fewest.entry(loc).or_insert(usize::MAX);
            *f = (*f).min(p.len());
        }
    }
    let mut compared = 0;
    for (loc, plan) in planner.plan_all(start, Objective::LeastEnergy).unwrap() {
        let plan = plan.expect("every grid location is reachable");
        // The plan does what it says.
        let res = sim.run(&plan.program.symbols, start, Some(&loc)).unwrap();
        assert_eq!(res.verdict, Verdict::ReachedTarget, "{loc}");
        assert_eq!(res.energy_used, plan.energy);
        match least.get(&loc) {
            Some(&(brute, _)) if plan.steps <= N => {
                assert_eq!(plan.energy, brute, "{loc}: {}", plan.program);
                compared += 1;
            }
            // The optimum is longer than N: no program of up to N may beat it.
            Some(&(brute, _)) => assert!(plan.energy <= brute, "{loc}"),
            None => assert!(plan.steps > N, "{loc}"),
        }
    }
    assert!(compared >= 10, "{compared}");
    for (loc, plan) in planner.plan_all(start, Objective::FewestSteps).unwrap() {
        let plan = plan.unwrap();
        match fewest.get(&loc) {
            Some(&brute) => assert_eq!(plan.steps, brute, "{loc}"),
            None => assert!(plan.steps > N, "{loc}"),
        }
        // Of the programs that short, the least energy.
        if let Some(&(e, n)) = least.get(&loc)
            && n == plan.steps
        {
            assert_eq!(plan.energy, e, "{loc}");
        }
    }
}

#[test]
fn every_shipped_map_has_every_location_reachable() {
    let (profile, rule) = defaults();
    for name in Map::builtin_names() {
        let map = Map::builtin(name).unwrap();
        assert!(map.locations.len() >= 7, "{name}");
        // Locations on the 11 cm lattice, start heading a multiple of 90°.
        for l in &map.locations {
            let on = |v: f64| ((v / 5.5).round() * 5.5 - v).abs() < 1e-9;
            assert!(on(l.x) && on(l.y), "{name}/{}", l.name);
        }
        let planner = Planner::from_map(&map, &profile, &rule).unwrap();
        for (loc, plan) in planner
            .plan_all(map.start_pose(), Objective::LeastEnergy)
            .unwrap()
        {
            let plan = plan.unwrap_or_else(|| panic!("{name}: {loc} unreachable"));
            assert!(plan.energy < i32::from(rule.capacity), "{name}/{loc}");
        }
    }
}

/// Geneva, facing east (the start of the Swiss-map tasks).
fn geneve_east(map: &Map) -> Pose {
    Pose {
        theta: 0.0,
        ..map.pose_at("geneve").unwrap()
    }
}

#[test]
fn the_justhink_map_prefers_long_cheap_roads() {
    let (profile, rule) = defaults();
    let map = Map::builtin("justhink").unwrap();
    let planner = Planner::from_map(&map, &profile, &rule).unwrap();
    let start = geneve_east(&map);
    let cheap = planner
        .plan(start, "st_gallen", Objective::LeastEnergy)
        .unwrap()
        .unwrap();
    let short = planner
        .plan(start, "st_gallen", Objective::FewestSteps)
        .unwrap()
        .unwrap();
    assert!(short.steps < cheap.steps, "{cheap:?} {short:?}");
    assert!(short.energy > cheap.energy);
    let json = serde_json::to_value(&cheap).unwrap();
    assert_eq!(json["steps"], cheap.steps);
    assert_eq!(json["energy"], cheap.energy);
    assert_eq!(json["program"][0], "up");
}

#[test]
fn feedback_says_how_far_from_the_best_and_where() {
    let (profile, rule) = defaults();
    let map = Map::builtin("justhink").unwrap();
    let planner = Planner::from_map(&map, &profile, &rule).unwrap();
    let start = geneve_east(&map);
    let best = planner
        .plan(start, "luzern", Objective::LeastEnergy)
        .unwrap()
        .unwrap();
    let f = planner
        .feedback(&best.program.symbols, start, "luzern")
        .unwrap();
    assert_eq!(f.verdict, Verdict::ReachedTarget);
    assert_eq!(f.difference, Some(0));
    assert_eq!(
        f.outcome,
        Outcome::ReachedBest {
            energy: best.energy
        }
    );
    // Straight up the west road to bern, then the grey short cut east: dearer, and wrong from
    // the first symbol (turning north).
    let detour = program("rotate_left rotate_left up up rotate_right rotate_right up up up");
    let f = planner.feedback(&detour, start, "luzern").unwrap();
    assert_eq!(f.verdict, Verdict::ReachedTarget, "{f:?}");
    let d = f.difference.unwrap();
    assert!(d > 1, "{f:?}");
    assert_eq!(
        f.outcome,
        Outcome::ReachedMore {
            energy: f.energy,
            best: best.energy,
            first_costly_step: Some(1)
        }
    );
    // A program that stops short.
    let f = planner
        .feedback(&program("up up"), start, "luzern")
        .unwrap();
    assert_eq!(f.verdict, Verdict::FinishedElsewhere);
    assert_eq!(f.difference, None);
    assert_eq!(
        f.outcome,
        Outcome::WrongPlace {
            stopped_at: None,
            target: "luzern".into()
        }
    );
    // One that drives off the map: blamed on the step during which the body left.
    let f = planner
        .feedback(&program("rotate_right up up"), start, "luzern")
        .unwrap();
    assert_eq!(f.verdict, Verdict::LeftMap);
    assert_eq!(f.outcome, Outcome::LeftMap { step: 2 });
}

/// A small fixed-seed generator (splitmix64), so the sweeps below are the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random start that holds the body: a location in a heading of 45° steps, or anywhere on
/// the sheet in any heading.
fn random_start(rng: &mut Rng, sim: &Simulator) -> Pose {
    let map = sim.map();
    loop {
        let pose = if rng.below(2) == 0 {
            let l = &map.locations[rng.below(map.locations.len())];
            Pose::new_deg(l.x, l.y, 45.0 * rng.below(8) as f64)
        } else {
            Pose::new_deg(
                rng.unit() * map.width(),
                rng.unit() * map.height(),
                rng.unit() * 360.0 - 180.0,
            )
        };
        if sim.holds_body(&pose) {
            return pose;
        }
    }
}

#[test]
fn the_simulator_leaves_the_map_exactly_where_the_planner_prunes() {
    let (profile, rule) = defaults();
    let mut rng = Rng(24);
    for name in Map::builtin_names() {
        let map = Map::builtin(name).unwrap();
        let sim = Simulator::new(&map, &profile, &rule).unwrap();
        let mut left = 0;
        for _ in 0..400 {
            let start = random_start(&mut rng, &sim);
            let len = 1 + rng.below(10);
            let p: Vec<Symbol> = (0..len).map(|_| Symbol::ALL[rng.below(6)]).collect();
            let res = sim.run(&p, start, None).unwrap();
            // The planner's moves, one after another, from the same start.
            let mut pose = start;
            let mut pruned = None;
            for (i, &s) in p.iter().enumerate() {
                match sim.drive_raw(pose, s) {
                    Some((next, _)) => pose = next,
                    None => {
                        pruned = Some(i + 1);
                        break;
                    }
                }
            }
            let k = res.steps.len();
            match res.verdict {
                Verdict::LeftMap => {
                    assert_eq!(pruned, Some(k), "{name}: {start:?} {p:?}");
                    left += 1;
                }
                // The energy ran out first: the planner may prune that step, never an earlier.
                Verdict::OutOfEnergy => {
                    assert!(pruned.is_none_or(|j| j >= k), "{name}: {start:?} {p:?}")
                }
                _ => {
                    assert_eq!(pruned, None, "{name}: {start:?} {p:?}");
                    assert!(pose.distance(&res.pose.into()) < 1e-9);
                    for t in &res.trajectory {
                        assert!(map.holds_body(&t.pose, &profile), "{name}: {p:?} {t:?}");
                    }
                }
            }
        }
        // The sweep drives off the sheet often enough to test the rule.
        assert!(left >= 40, "{name}: only {left} runs left the map");
    }
}

#[test]
fn every_plan_keeps_the_body_on_the_sheet() {
    let (profile, rule) = defaults();
    for name in Map::builtin_names() {
        let map = Map::builtin(name).unwrap();
        let planner = Planner::from_map(&map, &profile, &rule).unwrap();
        let sim = planner.simulator();
        let mut starts = vec![map.start_pose()];
        starts.extend(map.locations.iter().map(|l| Pose::new_deg(l.x, l.y, 0.0)));
        for start in starts {
            for (loc, plan) in planner.plan_all(start, Objective::LeastEnergy).unwrap() {
                let plan = plan.unwrap_or_else(|| panic!("{name}: {loc} unreachable"));
                let res = sim.run(&plan.program.symbols, start, Some(&loc)).unwrap();
                assert_eq!(res.verdict, Verdict::ReachedTarget, "{name}/{loc}");
                for t in &res.trajectory {
                    assert!(map.holds_body(&t.pose, &profile), "{name}/{loc}: {t:?}");
                }
            }
        }
    }
}

#[test]
fn on_the_grid_nothing_drives_along_the_edge() {
    let (profile, rule) = defaults();
    let map = Map::builtin("grid").unwrap();
    let planner = Planner::from_map(&map, &profile, &rule).unwrap();
    let sim = planner.simulator();
    let a1 = Pose::new_deg(11.0, 11.0, 0.0);
    // b1, c1, then an arc right that would end at y = 0: the body leaves the sheet during it.
    let res = sim.run(&program("up up forward_right"), a1, None).unwrap();
    assert_eq!(res.verdict, Verdict::LeftMap);
    assert_eq!(res.steps.len(), 3);
    assert!(res.steps[..2].iter().all(|s| s.completed));
    assert!(
        sim.drive_raw(res.steps[1].pose.into(), Symbol::ForwardRight)
            .is_none()
    );
    // No plan to e1, from a1 in any heading and by either objective, comes nearer the bottom
    // edge than the body's half width.
    let half = profile.body.half_width_cm;
    for heading in [0.0, 90.0, 180.0, -90.0] {
        let start = Pose::new_deg(11.0, 11.0, heading);
        for objective in [Objective::LeastEnergy, Objective::FewestSteps] {
            let plan = planner.plan(start, "e1", objective).unwrap().unwrap();
            let res = sim.run(&plan.program.symbols, start, Some("e1")).unwrap();
            assert_eq!(res.verdict, Verdict::ReachedTarget);
            let lowest = res
                .trajectory
                .iter()
                .map(|t| t.pose.y)
                .fold(f64::INFINITY, f64::min);
            assert!(
                lowest >= half,
                "{heading}° {objective:?}: {} {lowest}",
                plan.program
            );
        }
    }
}

#[test]
fn a_start_off_the_sheet_is_refused() {
    let (profile, rule) = defaults();
    let map = Map::builtin("line").unwrap();
    let planner = Planner::from_map(&map, &profile, &rule).unwrap();
    let sim = planner.simulator();
    // 3 cm from the left edge: the back (3 cm) fits facing +x, the front arc (8 cm) does not
    // facing −x.
    let east = Pose::new_deg(3.0, 16.5, 0.0);
    assert!(sim.run(&program("up"), east, None).is_ok());
    let west = Pose::new_deg(3.0, 16.5, 180.0);
    let e = sim.run(&program("up"), west, None).unwrap_err();
    assert!(matches!(e, SimError::StartOffSheet { .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("does not fit") && text.contains("x 3.0 cm"),
        "{text}"
    );
    assert!(matches!(
        planner.plan(west, "tree", Objective::LeastEnergy),
        Err(PlanError::Sim(SimError::StartOffSheet { .. }))
    ));
    assert!(planner.feedback(&program("up"), west, "tree").is_err());
}

#[test]
fn a_search_past_its_bound_leaves_a_reached_run_without_a_best() {
    let (profile, rule) = defaults();
    let map = Map::builtin("justhink").unwrap();
    let planner = Planner::from_map(&map, &profile, &rule)
        .unwrap()
        .with_max_states(50);
    let start = geneve_east(&map);
    let p = program("up up forward_left up");
    assert!(matches!(
        planner.plan(start, "luzern", Objective::LeastEnergy),
        Err(PlanError::SearchLimit(50))
    ));
    let f = planner.feedback(&p, start, "luzern").unwrap();
    assert_eq!(f.outcome, Outcome::Reached { energy: f.energy });
    assert_eq!((f.best_energy, f.difference), (None, None));
}

#[test]
fn print_is_true_scale_at_300_dpi() {
    let map = Map::from_toml_str(
        r#"
name = "scale"
size_cm = [33.0, 11.0]
start = { x = 5.0, y = 5.0 }
decorations = [{ shape = "rect", x = 11.0, y = 0.0, w = 11.0, h = 11.0, darkness = 1.0 }]
"#,
    )
    .unwrap();
    let img = render::print_image(&map, 300.0).unwrap();
    let px_per_cm: f64 = 300.0 / 2.54;
    assert_eq!(img.width(), (33.0 * px_per_cm).round() as u32);
    let row = img.height() / 2;
    let dark = (0..img.width())
        .filter(|&i| img.get_pixel(i, row).0[0] < 128)
        .count() as f64;
    let want = 11.0 / 2.54 * 300.0; // 1299.2 px
    assert!((dark - want).abs() <= 1.0, "{dark} vs {want}");
    let png = render::print_png(&map, 300.0).unwrap();
    assert_eq!(image::load_from_memory(&png).unwrap().width(), img.width());
    assert!(matches!(
        render::print_png(&map, 0.0),
        Err(render::RenderError::BadResolution(_))
    ));
}

#[test]
fn preview_shows_the_path() {
    let (profile, rule) = defaults();
    let map = Map::builtin("grid").unwrap();
    let res = hpl_playground::simulate(
        &map,
        &program("up forward_left up"),
        map.start_pose(),
        &profile,
        &rule,
    )
    .unwrap();
    let png = render::preview_png(&map, &res.poses(), &Default::default()).unwrap();
    let img = image::load_from_memory(&png).unwrap().to_rgb8();
    assert_eq!(img.width(), (66.0 * render::PREVIEW_PX_PER_CM) as u32);
    let red = img.pixels().filter(|p| p.0 == [220, 20, 20]).count();
    assert!(red > 100, "{red}");
    let s = render::PREVIEW_PX_PER_CM;
    // The midpoint of the first step (16.5, 11) is on the red path.
    let p = img
        .get_pixel((16.5 * s) as u32, ((55.0 - 11.0) * s) as u32)
        .0;
    assert!(p[0] > 200 && p[1] < 80, "{p:?}");
}

#[test]
fn world_files_hold_the_map() {
    let map = Map::builtin("grid").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files = world::playground(&map, dir.path().join("w")).unwrap();
    assert!(files.playground.ends_with("grid.playground"));
    let xml = std::fs::read_to_string(&files.playground).unwrap();
    assert!(
        xml.contains("<world w=\"66\" h=\"55\" color=\"white\" groundTexture=\"grid.png\" />"),
        "{xml}"
    );
    assert!(
        xml.contains("<robot type=\"thymio2\" x=\"11\" y=\"11\" angle=\"0\""),
        "{xml}"
    );
    assert!(xml.starts_with("<!DOCTYPE aseba-playground>"));
    let tex = image::open(&files.texture).unwrap().to_luma8();
    assert_eq!((tex.width(), tex.height()), (660, 550));
    // Row 0 is the top: the grey cell d4 (38.5..49.5, 38.5..49.5) is near the top of the image.
    assert_eq!(tex.get_pixel(440, 110).0[0], 102);
    assert_eq!(tex.get_pixel(165, 165).0[0], 255);
    // The texture is the simulator's ground, pixel for pixel.
    let ground = Ground::new(&map, 10.0);
    assert_eq!(ground.image().as_raw(), tex.as_raw());
    let (profile, rule) = defaults();
    let from_texture =
        Simulator::with_ground(&map, Ground::from_image(&map, tex), &profile, &rule).unwrap();
    let own = Simulator::new(&map, &profile, &rule).unwrap();
    let p = program("up up forward_left up rotate_right");
    assert_eq!(
        from_texture.run(&p, map.start_pose(), None).unwrap(),
        own.run(&p, map.start_pose(), None).unwrap()
    );
}

fn err(toml: &str) -> String {
    Map::from_toml_str(toml).unwrap_err().to_string()
}

#[test]
fn map_validation_names_the_problem() {
    let head = "name = \"m\"\nsize_cm = [44.0, 22.0]\nstart = { location = \"a\" }\n";
    let locs = "[[locations]]\nname = \"a\"\nx = 11.0\ny = 11.0\n[[locations]]\nname = \"b\"\nx = 22.0\ny = 11.0\n";
    assert!(Map::from_toml_str(&format!("{head}{locs}")).is_ok());
    let e = err(&format!(
        "{head}{locs}[[paths]]\nfrom = \"a\"\nto = \"c\"\ndarkness = 0.5\n"
    ));
    assert!(e.contains("`c`"), "{e}");
    let e = err(&format!(
        "{head}{locs}[[paths]]\nfrom = \"a\"\nto = \"b\"\ndarkness = 1.5\n"
    ));
    assert!(e.contains("0..=1") && e.contains("1.5"), "{e}");
    let e = err(&format!(
        "{head}{locs}[[paths]]\nfrom = \"a\"\nto = \"b\"\ndarkness = 0.5\nwidth_cm = 0.0\n"
    ));
    assert!(e.contains("width_cm"), "{e}");
    let e = err(&format!(
        "{head}{locs}[[locations]]\nname = \"a\"\nx = 33.0\ny = 11.0\n"
    ));
    assert!(e.contains("used twice"), "{e}");
    let e = err(&format!(
        "{head}[[locations]]\nname = \"a\"\nx = 50.0\ny = 11.0\n"
    ));
    assert!(e.contains("outside"), "{e}");
    let e = err("name = \"m\"\nsize_cm = [44.0, 22.0]\nstart = { location = \"zz\" }\n");
    assert!(e.contains("the start") && e.contains("zz"), "{e}");
    let e = err("name = \"Big Map\"\nsize_cm = [44.0, 22.0]\nstart = { x = 1.0, y = 1.0 }\n");
    assert!(e.contains("Big Map"), "{e}");
    let e = err("name = \"m\"\nsize_cm = [-4.0, 22.0]\nstart = { x = 1.0, y = 1.0 }\n");
    assert!(e.contains("size_cm"), "{e}");
    let e = err(
        "name = \"m\"\nsize_cm = [44.0, 22.0]\nbackground = 2.0\nstart = { x = 1.0, y = 1.0 }\n",
    );
    assert!(e.contains("background"), "{e}");
    let e = err("name = \"m\"\nsize_cm = [44.0, 22.0]\nstart = { x = 1.0, y = 1.0 }\ncolour = 3\n");
    assert!(e.contains("colour"), "{e}");
    assert!(matches!(
        Map::from_toml_str("name = "),
        Err(MapError::Toml(_))
    ));
    assert!(matches!(
        Map::load("/nonexistent/map.toml"),
        Err(MapError::Io { .. })
    ));
    assert!(matches!(
        Map::resolve("nope"),
        Err(MapError::UnknownBuiltin { .. })
    ));
    assert_eq!(Map::resolve("grid").unwrap().name, "grid");
}

#[test]
fn a_start_names_its_place_and_heading() {
    let (profile, rule) = defaults();
    let map = Map::builtin("justhink").unwrap();
    let east = map.start_at(Some("geneve"), Some(0.0)).unwrap();
    assert_eq!((east.x, east.y, east.theta), (11.0, 11.0, 0.0));
    // A heading alone turns the robot at the map's start location.
    let at = map.start_at(None, Some(-90.0)).unwrap();
    assert_eq!((at.x, at.y), (44.0, 33.0));
    assert_eq!(at.theta_deg(), -90.0);
    assert_eq!(map.start_at(None, None).unwrap(), map.start_pose());
    assert!(map.start_at(None, Some(f64::NAN)).is_err());
    assert!(map.start_at(Some("paris"), Some(0.0)).is_err());
    let sim = Simulator::new(&map, &profile, &rule).unwrap();
    let res = sim.run(&program("up"), east, None).unwrap();
    assert_eq!(
        res.start,
        StartPose {
            location: Some("geneve".into()),
            x: 11.0,
            y: 11.0,
            heading_deg: 0.0
        }
    );
    assert_eq!(res.start.to_string(), "from geneve facing 0°");
    let between = sim.start_of(&Pose::new_deg(16.5, 11.0, 90.0));
    assert_eq!(between.location, None);
    assert_eq!(between.to_string(), "from (16.5, 11.0) facing 90°");
    let json = serde_json::to_value(&res).unwrap();
    assert_eq!(
        json["start"],
        serde_json::json!({"location": "geneve", "x": 11.0, "y": 11.0, "heading_deg": 0.0})
    );
    let plan = Planner::new(sim)
        .plan(east, "interlaken", Objective::LeastEnergy)
        .unwrap()
        .unwrap();
    assert_eq!(plan.start, res.start);
}

#[test]
fn starting_at_a_location_uses_the_map_heading() {
    let map = Map::builtin("justhink").unwrap();
    let p: Pose = map.pose_at("bern").unwrap();
    assert_eq!((p.x, p.y), (11.0, 33.0));
    assert_eq!(p.theta, map.start_pose().theta);
    assert_eq!(p.theta, 90f64.to_radians());
    assert!(map.pose_at("paris").is_err());
}
