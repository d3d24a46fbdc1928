//! Every shipped task can be solved (by the planner, or by a child's obvious program), and
//! wrong programs fail it for the right reason.

use hpl_core::{EnergyRule, Program, RobotProfile};
use hpl_playground::planner::{Objective, Planner};
use hpl_playground::tasks;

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
            assert!(!check.reasons.is_empty());
            assert!(check.message.starts_with("Not yet"), "{}", check.message);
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
    assert!(check.reasons[0].contains("budget"), "{:?}", check.reasons);

    // Reaching Chur the expensive way fails "within 3 % of the best".
    let task = tasks::find("chur-best").unwrap();
    let short = planner
        .plan(task.start(&map).unwrap(), &task.to, Objective::FewestSteps)
        .unwrap()
        .unwrap();
    let check = task.check(&short.program.symbols, &profile, &rule).unwrap();
    assert!(!check.passed);
    assert!(
        check.message.contains("away from the best"),
        "{}",
        check.message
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
        check.reasons.iter().any(|r| r.contains("at most 3")),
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
        check.reasons.iter().any(|r| r.contains("must use")),
        "{check:?}"
    );
}
