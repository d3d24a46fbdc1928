//! Every shipped task can be solved (by the planner, or by a child's obvious program), and
//! wrong programs fail it for the right reason.

use hpl_core::{EnergyRule, Program, RobotProfile};
use hpl_playground::planner::{Objective, Planner};
use hpl_playground::tasks;
use hpl_playground::{Outcome, Unmet};

fn program(text: &str) -> Program {
    text.parse().unwrap()
}

#[test]
fn every_task_is_solvable_and_wrong_programs_fail() {
    let profile = RobotProfile::default();
    let rule = EnergyRule::default();
    for task in tasks::all().unwrap() {
        let map = task.load_map().unwrap();
        let start = task.start(&map).unwrap();
        let planner = Planner::from_map(&map, &profile, &rule).unwrap();
        let mut candidates = Vec::new();
        for objective in [Objective::LeastEnergy, Objective::FewestSteps] {
            if let Some(plan) = planner.plan(start, &task.to, objective).unwrap() {
                candidates.push(plan.program);
            }
        }
        // What a child would write for the tasks that ask for a particular symbol.
        candidates.push(program("rotate_left rotate_left up up"));
        candidates.push(program("forward_left"));
        let passing: Vec<&Program> = candidates
            .iter()
            .filter(|p| task.check(&p.symbols, &profile, &rule).unwrap().passed)
            .collect();
        assert!(
            !passing.is_empty(),
            "task {} has no passing program",
            task.id
        );
        println!("{:<18} solved by {}", task.id, passing[0].to_arrows());

        // An empty program and a step the wrong way both fail, and say why.
        for wrong in [
            Program::default(),
            program("rotate_left rotate_left rotate_left rotate_left up"),
        ] {
            let check = task.check(&wrong.symbols, &profile, &rule).unwrap();
            assert!(
                !check.passed,
                "task {}: {} passed",
                task.id,
                wrong.to_arrows()
            );
            // It did not reach the target, or it broke a clause: the check says which.
            assert!(
                !matches!(
                    check.outcome,
                    Outcome::ReachedBest { .. }
                        | Outcome::ReachedMore { .. }
                        | Outcome::Reached { .. }
                ) || !check.unmet.is_empty(),
                "task {}: {check:?}",
                task.id
            );
        }
    }
}

#[test]
fn budgets_and_optimality_rules_bite() {
    let profile = RobotProfile::default();
    let rule = EnergyRule::default();
    // The fewest-arrows route to St. Gallen costs more than the budget.
    let task = tasks::find("st-gallen-budget").unwrap();
    let map = task.load_map().unwrap();
    let planner = Planner::from_map(&map, &profile, &rule).unwrap();
    let start = task.start(&map).unwrap();
    let short = planner
        .plan(start, &task.to, Objective::FewestSteps)
        .unwrap()
        .unwrap();
    let check = task.check(&short.program.symbols, &profile, &rule).unwrap();
    assert_eq!(check.verdict, hpl_playground::Verdict::ReachedTarget);
    assert!(!check.passed, "{check:?}");
    assert!(
        matches!(check.unmet[..], [Unmet::OverBudget { budget: 12500, .. }]),
        "{check:?}"
    );

    // Reaching Chur the expensive way fails "within 3 % of the best".
    let task = tasks::find("chur-best").unwrap();
    let short = planner
        .plan(task.start(&map).unwrap(), &task.to, Objective::FewestSteps)
        .unwrap()
        .unwrap();
    let check = task.check(&short.program.symbols, &profile, &rule).unwrap();
    assert!(!check.passed);
    assert!(
        matches!(check.unmet[..], [Unmet::FarFromBest { percent, .. }] if percent == 3.0),
        "{check:?}"
    );
    assert!(
        matches!(check.outcome, Outcome::ReachedMore { .. }),
        "{check:?}"
    );

    // Too many arrows for the zigzag; no turn for "turn on the spot".
    let task = tasks::find("zigzag").unwrap();
    let check = task
        .check(
            &program("forward_left up forward_right up").symbols,
            &profile,
            &rule,
        )
        .unwrap();
    assert!(
        check.unmet.contains(&Unmet::TooManyArrows {
            used: 4,
            allowed: 3
        }),
        "{check:?}"
    );
    let task = tasks::find("turn-on-the-spot").unwrap();
    let check = task
        .check(
            &program("forward_left forward_left").symbols,
            &profile,
            &rule,
        )
        .unwrap();
    assert!(!check.passed);
    assert!(
        check
            .unmet
            .iter()
            .any(|u| matches!(u, Unmet::MustUse { .. })),
        "{check:?}"
    );
}

/// The least energy of any program of at most `max_len` symbols from `start` that ends on
/// `target`, found by trying every one (depth first, a prefix's moves driven once): the
/// reference the planner is held to. Moves the simulator would stop on (the body off the sheet,
/// the energy spent) end a branch, as they end a run.
fn least_energy_by_trying_all(
    sim: &hpl_playground::Simulator,
    start: hpl_core::Pose,
    target: &str,
    max_len: usize,
) -> Option<i32> {
    let cpe = i64::from(sim.rule().cost_per_energy);
    let capacity = i64::from(sim.rule().capacity);
    let mut best: Option<i64> = None;
    let mut stack = vec![(start, 0i64, 0usize)];
    while let Some((pose, raw, len)) = stack.pop() {
        if len > 0 && sim.location_at(&pose) == Some(target) {
            best = Some(best.map_or(raw, |b| b.min(raw)));
        }
        if len == max_len {
            continue;
        }
        for symbol in hpl_core::Symbol::ALL {
            if let Some((next, cost)) = sim.drive_raw(pose, symbol)
                && (raw + cost) / cpe < capacity
            {
                stack.push((next, raw + cost, len + 1));
            }
        }
    }
    best.map(|raw| i32::try_from(raw / cpe).unwrap())
}

#[test]
fn every_plan_and_answer_key_passes_and_nothing_shorter_is_cheaper() {
    let profile = RobotProfile::default();
    let rule = EnergyRule::default();
    for task in tasks::all().unwrap() {
        let map = task.load_map().unwrap();
        let start = task.start(&map).unwrap();
        let planner = Planner::from_map(&map, &profile, &rule).unwrap();
        let plan = planner
            .plan(start, &task.to, Objective::LeastEnergy)
            .unwrap()
            .unwrap_or_else(|| panic!("task {}: no plan", task.id));
        let check = task.check(&plan.program.symbols, &profile, &rule).unwrap();
        // The planned program reaches the target from the task's start and is the best.
        assert_eq!(
            check.verdict,
            hpl_playground::Verdict::ReachedTarget,
            "task {}: {}",
            task.id,
            plan.program
        );
        assert_eq!(check.best_energy, Some(plan.energy), "task {}", task.id);
        // Tasks that limit the arrows may rule out the least-energy program; every other
        // clause it meets.
        if task.max_steps.is_none_or(|n| plan.program.len() <= n) && task.must_use.is_empty() {
            assert!(check.passed, "task {}: {} {check:?}", task.id, plan.program);
        }
        // The teacher's answer key passes.
        let answer = task.answer_program().unwrap();
        let check = task.check(&answer.symbols, &profile, &rule).unwrap();
        assert!(
            check.passed,
            "task {}: answer {} {check:?}",
            task.id, answer
        );
        // No program of up to five symbols is cheaper than the plan (beyond the drift slack).
        let sim = planner.simulator();
        if let Some(e) = least_energy_by_trying_all(sim, start, &task.to, 5) {
            assert!(
                e + hpl_playground::planner::DRIFT_SLACK_ENERGY >= plan.energy,
                "task {}: a program of ≤ 5 symbols uses {e}, the plan {}",
                task.id,
                plan.energy
            );
        }
        println!(
            "{:<18} best {} ({}), answer {}",
            task.id,
            plan.program.to_arrows(),
            plan.energy,
            answer.to_arrows()
        );
    }
}
