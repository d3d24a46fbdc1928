//! Prints the least-energy and fewest-symbols program from each shipped map's start to every
//! location, with the search time. `cargo run --release -p hpl-playground --example best_routes`
use hpl_core::{EnergyRule, RobotProfile};
use hpl_playground::Map;
use hpl_playground::planner::{Objective, Planner};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (profile, rule) = (RobotProfile::default(), EnergyRule::default());
    for name in Map::builtin_names() {
        let map = Map::builtin(name)?;
        let planner = Planner::from_map(&map, &profile, &rule)?;
        for objective in [Objective::LeastEnergy, Objective::FewestSteps] {
            let t = Instant::now();
            let all = planner.plan_all(map.start_pose(), objective)?;
            println!(
                "{name} {objective:?}: {:.3} s for all {} locations",
                t.elapsed().as_secs_f64(),
                all.len()
            );
            for (loc, plan) in all {
                match plan {
                    Some(p) => println!(
                        "  {loc:>10}: {:>5} energy, {:>2} symbols: {}",
                        p.energy,
                        p.steps,
                        p.program.to_arrows()
                    ),
                    None => println!("  {loc:>10}: unreachable"),
                }
            }
        }
    }
    Ok(())
}
