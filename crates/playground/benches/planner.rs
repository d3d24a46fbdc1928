//! Speed of the planner on the largest shipped map (`justhink`, 99 × 77 cm).
//! Run with `cargo bench -p hpl-playground`.

use hpl_core::{EnergyRule, RobotProfile};
use hpl_playground::Map;
use hpl_playground::planner::{Objective, Planner};
use std::sync::OnceLock;

fn main() {
    divan::main();
}

fn planner() -> &'static (Map, Planner) {
    static P: OnceLock<(Map, Planner)> = OnceLock::new();
    P.get_or_init(|| {
        let map = Map::builtin("justhink").expect("shipped map");
        let planner = Planner::from_map(&map, &RobotProfile::default(), &EnergyRule::default())
            .expect("default profile and rule");
        (map, planner)
    })
}

/// Least energy from the start to the farthest town.
#[divan::bench(sample_count = 10)]
fn least_energy_to_st_gallen() -> usize {
    let (map, p) = planner();
    p.plan(map.start_pose(), "st_gallen", Objective::LeastEnergy)
        .expect("plan")
        .map_or(0, |plan| plan.steps)
}

/// Fewest symbols from the start to the farthest town.
#[divan::bench(sample_count = 10)]
fn fewest_steps_to_st_gallen() -> usize {
    let (map, p) = planner();
    p.plan(map.start_pose(), "st_gallen", Objective::FewestSteps)
        .expect("plan")
        .map_or(0, |plan| plan.steps)
}

/// Least energy to every town in one search.
#[divan::bench(sample_count = 10)]
fn least_energy_to_all() -> usize {
    let (map, p) = planner();
    p.plan_all(map.start_pose(), Objective::LeastEnergy)
        .expect("plan")
        .len()
}

/// Building the simulator and planner (ground raster, primitives).
#[divan::bench(sample_count = 10)]
fn build_planner() -> Planner {
    let (map, _) = planner();
    Planner::from_map(map, &RobotProfile::default(), &EnergyRule::default()).expect("planner")
}
