//! The planner: the least-energy (or fewest-symbols) program from a pose to a location, and
//! feedback on a child's program.
//!
//! # The search
//!
//! Dijkstra's algorithm over the poses the six primitives reach from the start. A pose is keyed
//! to 1 mm and 1° (the primitives land within 0.3 mm and 0.1° of the ideal lattice, so nearby
//! poses that the ideal geometry would make equal share a key); the first pose to reach a key
//! with the lowest cost stands for it. From 11 cm steps, 45° turns and quarter arcs of 11 cm
//! the positions form a lattice (the 11 cm grid plus its 45° copies), so the graph is finite on
//! a finite sheet within a finite energy.
//!
//! Every edge is one symbol, costed by the simulator ([`Simulator`]) from that edge's own start
//! pose, so the cost depends on the darkness under the sensors along that very move. The cost
//! is the energy rule's raw cost (the sum of [`hpl_core::EnergyRule::tick_cost`]); the energy a
//! program uses is `floor(raw / cost_per_energy)` (the meter's carry makes that exact), so the
//! least raw cost is the least energy, and raw costs add up along a path where rounded energies
//! would not. Moves during which part of the robot's body leaves the sheet are pruned (after
//! any tick: [`Simulator::drive_raw`], the rule the simulator stops a run with), and so are poses
//! whose energy reaches the capacity (the robot would stop). A start whose body is off the sheet
//! is refused.
//!
//! The objective orders costs as (raw, symbols) for [`Objective::LeastEnergy`] and as
//! (symbols, raw) for [`Objective::FewestSteps`]. A program reaches the target when it ends
//! with the centre within the simulator's visit radius ([`crate::sim::VISIT_RADIUS_CM`]) of the target's centre, in any
//! heading, as in the simulator's verdict.
//!
//! The returned plan's energy is the simulator's for the whole program. It equals the search's
//! own figure except when a pose that stands for its key differs from the program's own pose by
//! the sub-millimetre drift of the primitives and a sensor crosses a pixel edge one tick apart;
//! that can make it differ by a unit or two of energy (out of about a thousand per step).
//!
//! # Feedback
//!
//! [`Planner::feedback`] runs the child's program and states how it ended as an [`Outcome`]:
//! the step during which the body left the sheet or the energy ran out (as the simulator
//! stopped), the place it ended on otherwise, and, on the target, its energy against the least
//! possible. A program within one unit of energy of the best (the primitives' sub-millimetre
//! drift) reached the best. Only a program dearer than that gets a `first_costly_step`: the
//! planner runs again from the pose after every symbol, and the first symbol after which the
//! cost so far plus the best remaining cost exceeds the best cost (again by more than one unit)
//! is where the program leaves every least-energy way.

use crate::map::{Map, PoseDeg, StartPose};
use crate::outcome::Outcome;
use crate::sim::{SimError, Simulator, Verdict};
use hpl_core::motion::Pose;
use hpl_core::{EnergyRule, Program, RobotProfile, Symbol};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// Default bound on the poses one search may create.
pub const DEFAULT_MAX_STATES: usize = 4_000_000;

/// What the planner minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Least energy; of equal energies, fewest symbols.
    LeastEnergy,
    /// Fewest symbols; of equal lengths, least energy.
    FewestSteps,
}

/// Why no plan could be searched for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The profile or rule is invalid, or the target unknown.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The search grew past its bound.
    #[error("the search passed {0} poses without reaching the target; the map is too large")]
    SearchLimit(usize),
}

/// A program found by the planner. Serialises to the `hpl plan --json` shape
/// (`program`, `energy`, `steps`, plus `target`, `objective` and the end pose).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The program (in JSON: an array of symbol ids).
    pub program: Program,
    /// Energy it uses, by the simulator.
    pub energy: i32,
    /// Number of symbols.
    pub steps: usize,
    /// The target location.
    pub target: String,
    /// What was minimised.
    pub objective: Objective,
    /// Where the program ends.
    pub end: PoseDeg,
    /// Where it starts.
    pub start: StartPose,
}

/// Feedback on a child's program (serialisable for the CLI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Feedback {
    /// The target.
    pub target: String,
    /// How the program's run ended.
    pub verdict: Verdict,
    /// Energy the program used (as far as it ran).
    pub energy: i32,
    /// The least-energy plan from the same start, if the target is reachable.
    pub best: Option<Plan>,
    /// The least energy, if the target is reachable.
    pub best_energy: Option<i32>,
    /// `energy − best_energy` when the program reached the target.
    pub difference: Option<i32>,
    /// How the run ended, as data: what every sentence of feedback is made from.
    pub outcome: Outcome,
}

type Key = (i32, i32, i16);

fn key(p: &Pose) -> Key {
    let deg = p.theta.to_degrees().round() as i32;
    (
        (p.x * 10.0).round() as i32,
        (p.y * 10.0).round() as i32,
        deg.rem_euclid(360) as i16,
    )
}

#[derive(Debug, Clone, Copy)]
struct Node {
    pose: Pose,
    raw: i64,
    steps: u32,
    parent: u32,
    symbol: u8,
}

const NO_PARENT: u32 = u32::MAX;

/// The result of one search: the node of each goal reached, and the tree.
struct Search {
    nodes: Vec<Node>,
}

impl Search {
    fn program(&self, mut idx: u32) -> Vec<Symbol> {
        let mut out = Vec::new();
        while self.nodes[idx as usize].parent != NO_PARENT {
            let n = &self.nodes[idx as usize];
            out.push(Symbol::ALL[usize::from(n.symbol)]);
            idx = n.parent;
        }
        out.reverse();
        out
    }
}

/// A planner over one map, profile and rule.
#[derive(Debug, Clone)]
pub struct Planner {
    sim: Simulator,
    max_states: usize,
}

impl Planner {
    /// A planner using `sim`'s map, ground, profile and rule.
    pub fn new(sim: Simulator) -> Planner {
        Planner {
            sim,
            max_states: DEFAULT_MAX_STATES,
        }
    }

    /// A planner for a map with a profile and rule.
    ///
    /// # Errors
    /// [`PlanError::Sim`] when the profile or rule is invalid.
    pub fn from_map(
        map: &Map,
        profile: &RobotProfile,
        rule: &EnergyRule,
    ) -> Result<Planner, PlanError> {
        Ok(Planner::new(Simulator::new(map, profile, rule)?))
    }

    /// Sets the bound on the poses one search may create.
    pub fn with_max_states(mut self, max_states: usize) -> Planner {
        self.max_states = max_states;
        self
    }

    /// The simulator the planner costs moves with.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    fn target_index(&self, to: &str) -> Result<usize, PlanError> {
        let map = self.sim.map();
        map.locations
            .iter()
            .position(|l| l.name == to)
            .ok_or_else(|| {
                PlanError::Sim(SimError::UnknownLocation {
                    map: map.name.clone(),
                    name: to.to_string(),
                })
            })
    }

    /// Dijkstra from `from` until every wanted location has been settled (or nothing is left).
    /// Returns the tree and, per wanted location, its settled node.
    fn search(
        &self,
        from: Pose,
        objective: Objective,
        wanted: &[usize],
    ) -> Result<(Search, Vec<Option<u32>>), PlanError> {
        self.sim.check_start(&from)?;
        let map = self.sim.map();
        let rule = self.sim.rule();
        let cpe = i64::from(rule.cost_per_energy);
        let capacity = i64::from(rule.capacity);
        let order = |raw: i64, steps: u32| match objective {
            Objective::LeastEnergy => (raw, i64::from(steps)),
            Objective::FewestSteps => (i64::from(steps), raw),
        };
        let mut found: Vec<Option<u32>> = vec![None; wanted.len()];
        let mut left = wanted.len();
        let radius = self.sim.visit_radius_cm();
        let mut nodes = vec![Node {
            pose: from,
            raw: 0,
            steps: 0,
            parent: NO_PARENT,
            symbol: 0,
        }];
        let mut best: HashMap<Key, u32> = HashMap::new();
        best.insert(key(&from), 0);
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((order(0, 0), 0u32)));
        while let Some(Reverse((_, idx))) = heap.pop() {
            let node = nodes[idx as usize];
            if best.get(&key(&node.pose)) != Some(&idx) {
                continue; // a better path to this key came later
            }
            for (slot, &loc) in wanted.iter().enumerate() {
                let l = &map.locations[loc];
                if found[slot].is_none() && (l.x - node.pose.x).hypot(l.y - node.pose.y) <= radius {
                    found[slot] = Some(idx);
                    left -= 1;
                }
            }
            if left == 0 {
                break;
            }
            for (si, &symbol) in Symbol::ALL.iter().enumerate() {
                let Some((pose, cost)) = self.sim.drive_raw(node.pose, symbol) else {
                    continue;
                };
                let raw = node.raw + cost;
                if raw / cpe >= capacity {
                    continue;
                }
                let steps = node.steps + 1;
                let k = key(&pose);
                let better = match best.get(&k) {
                    None => true,
                    Some(&other) => {
                        let o = &nodes[other as usize];
                        order(raw, steps) < order(o.raw, o.steps)
                    }
                };
                if better {
                    if nodes.len() >= self.max_states {
                        return Err(PlanError::SearchLimit(self.max_states));
                    }
                    let new = nodes.len() as u32;
                    nodes.push(Node {
                        pose,
                        raw,
                        steps,
                        parent: idx,
                        symbol: si as u8,
                    });
                    best.insert(k, new);
                    heap.push(Reverse((order(raw, steps), new)));
                }
            }
        }
        Ok((Search { nodes }, found))
    }

    fn make_plan(
        &self,
        from: Pose,
        program: Vec<Symbol>,
        to: &str,
        objective: Objective,
    ) -> Result<Plan, PlanError> {
        let run = self.sim.run(&program, from, Some(to))?;
        Ok(Plan {
            steps: program.len(),
            program: Program::new(program),
            energy: run.energy_used,
            target: to.to_string(),
            objective,
            end: run.pose,
            start: run.start,
        })
    }

    /// The best program from `from` to the location `to`, or `None` if no program reaches it
    /// within the energy capacity without leaving the sheet.
    ///
    /// # Errors
    /// [`PlanError::Sim`] for an unknown location, [`PlanError::SearchLimit`] if the search
    /// grows past its bound.
    pub fn plan(
        &self,
        from: Pose,
        to: &str,
        objective: Objective,
    ) -> Result<Option<Plan>, PlanError> {
        let target = self.target_index(to)?;
        let (search, found) = self.search(from, objective, &[target])?;
        match found[0] {
            None => Ok(None),
            Some(idx) => Ok(Some(self.make_plan(
                from,
                search.program(idx),
                to,
                objective,
            )?)),
        }
    }

    /// The best program from `from` to every location, in one search (`None` where a location
    /// cannot be reached).
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub fn plan_all(
        &self,
        from: Pose,
        objective: Objective,
    ) -> Result<Vec<(String, Option<Plan>)>, PlanError> {
        let map = self.sim.map();
        let all: Vec<usize> = (0..map.locations.len()).collect();
        let (search, found) = self.search(from, objective, &all)?;
        let mut out = Vec::with_capacity(all.len());
        for (loc, idx) in map.locations.iter().zip(found) {
            let plan = match idx {
                None => None,
                Some(i) => Some(self.make_plan(from, search.program(i), &loc.name, objective)?),
            };
            out.push((loc.name.clone(), plan));
        }
        Ok(out)
    }

    /// The least raw cost from `from` to the location `target` (see the module notes), if
    /// reachable.
    fn best_raw(&self, from: Pose, target: usize) -> Result<Option<i64>, PlanError> {
        let (search, found) = self.search(from, Objective::LeastEnergy, &[target])?;
        Ok(found[0].map(|i| search.nodes[i as usize].raw))
    }

    /// Feedback on `program` from `from` towards `to`: how it ended ([`Outcome`]), its cost,
    /// the best cost and, when it was dearer, where it left every least-energy way (module
    /// notes). When the search for the best grows past its bound, a program on the target
    /// gets [`Outcome::Reached`] and no best.
    ///
    /// # Errors
    /// [`PlanError::Sim`] for an unknown location or a start off the sheet.
    pub fn feedback(
        &self,
        program: &[Symbol],
        from: Pose,
        to: &str,
    ) -> Result<Feedback, PlanError> {
        let target = self.target_index(to)?;
        let run = self.sim.run(program, from, Some(to))?;
        // A search past its bound leaves the run without a best to compare with (`Reached`).
        let (best, best_raw) = match self.search(from, Objective::LeastEnergy, &[target]) {
            Ok((search, found)) => match found[0] {
                None => (None, None),
                Some(i) => (
                    Some(self.make_plan(from, search.program(i), to, Objective::LeastEnergy)?),
                    Some(search.nodes[i as usize].raw),
                ),
            },
            Err(PlanError::SearchLimit(_)) => (None, None),
            Err(e) => return Err(e),
        };
        let best_energy = best.as_ref().map(|b| b.energy);
        let outcome = match run.verdict {
            Verdict::LeftMap | Verdict::OutOfEnergy => {
                Outcome::stopped(&run).expect("a run that stopped")
            }
            Verdict::FinishedElsewhere => Outcome::WrongPlace {
                stopped_at: run.reached.clone(),
                target: to.to_string(),
            },
            Verdict::ReachedTarget => match (best_energy, best_raw) {
                (Some(b), Some(best_raw)) if run.energy_used > b + DRIFT_SLACK_ENERGY => {
                    Outcome::ReachedMore {
                        energy: run.energy_used,
                        best: b,
                        first_costly_step: self
                            .first_costly_step(program, from, target, best_raw)?,
                    }
                }
                (Some(_), Some(_)) => Outcome::ReachedBest {
                    energy: run.energy_used,
                },
                _ => Outcome::Reached {
                    energy: run.energy_used,
                },
            },
        };
        let difference = match outcome {
            Outcome::ReachedBest { .. } | Outcome::ReachedMore { .. } => {
                best_energy.map(|b| run.energy_used - b)
            }
            _ => None,
        };
        Ok(Feedback {
            target: to.to_string(),
            verdict: run.verdict,
            energy: run.energy_used,
            best,
            best_energy,
            difference,
            outcome,
        })
    }

    /// The first step after which the cost so far plus the least cost from there on exceeds
    /// `best_raw` by more than the drift slack, walking `program` from `from` (module notes).
    fn first_costly_step(
        &self,
        program: &[Symbol],
        from: Pose,
        target: usize,
        best_raw: i64,
    ) -> Result<Option<usize>, PlanError> {
        let rule = self.sim.rule();
        let cpe = i64::from(rule.cost_per_energy);
        let capacity = i64::from(rule.capacity);
        let slack = cpe * i64::from(DRIFT_SLACK_ENERGY);
        let mut pose = from;
        let mut raw = 0i64;
        for (i, &symbol) in program.iter().enumerate() {
            // The program reached the target, so every one of its moves stays on the sheet.
            let Some((p, cost)) = self.sim.drive_raw(pose, symbol) else {
                return Ok(None);
            };
            pose = p;
            raw += cost;
            let rest = if raw / cpe >= capacity {
                None
            } else {
                match self.best_raw(pose, target) {
                    Ok(rest) => rest,
                    // Past the search's bound no step can be blamed for sure.
                    Err(PlanError::SearchLimit(_)) => return Ok(None),
                    Err(e) => return Err(e),
                }
            };
            if rest.is_none_or(|r| raw + r > best_raw + slack) {
                return Ok(Some(i + 1));
            }
        }
        Ok(None)
    }
}

/// Energy within which a program counts as reaching the best: one unit absorbs the
/// primitives' sub-millimetre drift (module notes).
pub const DRIFT_SLACK_ENERGY: i32 = 1;

/// The best program on `map` from `from` to the location `to` (see [`Planner::plan`]).
///
/// # Errors
/// As [`Planner::plan`], and [`PlanError::Sim`] for an invalid profile or rule.
pub fn plan(
    map: &Map,
    from: Pose,
    to: &str,
    profile: &RobotProfile,
    rule: &EnergyRule,
    objective: Objective,
) -> Result<Option<Plan>, PlanError> {
    Planner::from_map(map, profile, rule)?.plan(from, to, objective)
}

/// Feedback on a child's program (see [`Planner::feedback`]).
///
/// # Errors
/// As [`plan`].
pub fn feedback(
    map: &Map,
    program: &[Symbol],
    from: Pose,
    to: &str,
    profile: &RobotProfile,
    rule: &EnergyRule,
) -> Result<Feedback, PlanError> {
    Planner::from_map(map, profile, rule)?.feedback(program, from, to)
}
