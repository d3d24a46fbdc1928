//! The playground commands: `hpl map list|show|render|world`, `hpl sim`, `hpl plan`, and the
//! simulated run behind `hpl run` when no robot is given.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow};
use hpl_core::{EnergyRule, Program, RobotProfile, motion::Pose};
use hpl_playground::map::Map;
use hpl_playground::planner::{Objective, Planner};
use hpl_playground::sim::{SimResult, Simulator, Verdict};
use hpl_playground::{render, world};
use serde_json::json;

/// The map `hpl run` uses when none is given.
pub const DEFAULT_MAP: &str = "justhink";

fn map(spec: &str) -> Result<Map> {
    Map::resolve(spec).map_err(|e| anyhow!("{e}"))
}

fn start(map: &Map, from: Option<&str>) -> Result<Pose> {
    match from {
        None => Ok(map.start_pose()),
        Some(loc) => map.pose_at(loc).map_err(|e| anyhow!("--from: {e}")),
    }
}

/// `hpl map list`.
pub fn map_list(json: bool) -> Result<ExitCode> {
    let names = Map::builtin_names();
    if json {
        println!("{}", serde_json::to_string(&names)?);
    } else {
        for name in names {
            let m = map(name)?;
            println!(
                "{name:<10} {:>3.0} × {:>3.0} cm  {:>2} places  {}",
                m.width(),
                m.height(),
                m.locations.len(),
                m.title
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `hpl map show`.
pub fn map_show(spec: &str, json: bool) -> Result<ExitCode> {
    let m = map(spec)?;
    let summary = m.summary();
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "{} ({}): {} × {} cm",
            m.name,
            m.title,
            m.width(),
            m.height()
        );
        let s = m.start_pose();
        println!(
            "start: x {:.1} cm, y {:.1} cm, facing {:.0}°",
            s.x,
            s.y,
            s.theta_deg()
        );
        for l in &m.locations {
            println!("  {:<12} x {:>5.1} cm, y {:>5.1} cm", l.name, l.x, l.y);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `hpl map render M --print OUT.png [--dpi N] [--paper a4|a3|none]` or `--preview OUT.png`.
pub fn map_render(
    spec: &str,
    print: Option<&Path>,
    preview: Option<&Path>,
    dpi: f64,
    paper: &str,
) -> Result<ExitCode> {
    let m = map(spec)?;
    if print.is_none() && preview.is_none() {
        anyhow::bail!("say what to render: --print OUT.png (true scale) or --preview OUT.png");
    }
    let paper = match paper.to_ascii_lowercase().as_str() {
        "a4" => Some(render::Paper::A4),
        "a3" => Some(render::Paper::A3),
        "none" => None,
        other => anyhow::bail!("--paper must be a4, a3 or none, not {other:?}"),
    };
    if let Some(out) = print {
        if out.extension().and_then(|e| e.to_str()) == Some("pdf") {
            let paper = paper.unwrap_or(render::Paper::A4);
            let pdf = render::print_pdf(&m, dpi, paper).map_err(|e| anyhow!("{e}"))?;
            std::fs::write(out, pdf).with_context(|| format!("cannot write {}", out.display()))?;
            println!(
                "{}: {} ({} × {} cm) on {paper:?} pages at {dpi} dpi: print at 100 % (no \"fit to page\"), \
                 trim along the crop marks and tape the tiles edge to edge",
                out.display(),
                m.name,
                m.width(),
                m.height()
            );
            return Ok(ExitCode::SUCCESS);
        }
        let write = |path: &Path, png: Vec<u8>| {
            std::fs::write(path, png).with_context(|| format!("cannot write {}", path.display()))
        };
        let pages = match paper {
            None => vec![],
            Some(p) => render::print_pages(&m, dpi, p).map_err(|e| anyhow!("{e}"))?,
        };
        if pages.len() <= 1 {
            let png = render::print_png(&m, dpi).map_err(|e| anyhow!("{e}"))?;
            write(out, png)?;
            println!(
                "{}: {} at true scale, {:.0} × {:.0} cm at {dpi} dpi: print at 100 % (no \"fit to page\")",
                out.display(),
                m.name,
                m.width(),
                m.height()
            );
        } else {
            let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("map");
            for page in &pages {
                let path = out.with_file_name(format!("{stem}-r{}c{}.png", page.row, page.column));
                write(
                    &path,
                    render::page_png(page, dpi).map_err(|e| anyhow!("{e}"))?,
                )?;
            }
            println!(
                "{}: {} × {} cm on {} pages ({stem}-r1c1.png …): print each at 100 %, trim along the \
                 crop marks and tape the tiles edge to edge",
                m.name,
                m.width(),
                m.height(),
                pages.len()
            );
        }
    }
    if let Some(out) = preview {
        let png = render::preview_png(&m, &[]).map_err(|e| anyhow!("{e}"))?;
        std::fs::write(out, png).with_context(|| format!("cannot write {}", out.display()))?;
        println!("{}: preview of {}", out.display(), m.name);
    }
    Ok(ExitCode::SUCCESS)
}

/// `hpl map world M DIR`.
pub fn map_world(spec: &str, dir: &Path) -> Result<ExitCode> {
    let m = map(spec)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let files = world::playground(&m, dir).map_err(|e| anyhow!("{e}"))?;
    println!(
        "{} and {}: open with asebaplayground",
        files.playground.display(),
        files.texture.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The exit code of a simulated run: 0 when it completed (and reached the target, if any).
fn verdict_code(result: &SimResult) -> ExitCode {
    match result.verdict {
        Verdict::ReachedTarget => ExitCode::SUCCESS,
        Verdict::FinishedElsewhere if result.target.is_none() => ExitCode::SUCCESS,
        Verdict::OutOfEnergy => ExitCode::from(3),
        _ => ExitCode::from(5),
    }
}

/// What a simulated run prints.
pub struct SimRequest<'a> {
    /// Map name or TOML path.
    pub map: &'a str,
    /// Start location (default: the map's start).
    pub from: Option<&'a str>,
    /// A location the program should reach.
    pub to: Option<&'a str>,
    /// Write a preview with the trajectory here.
    pub render: Option<&'a Path>,
    /// JSON instead of text.
    pub json: bool,
}

/// `hpl sim`, and `hpl run` without a robot.
pub fn simulate(
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    request: &SimRequest<'_>,
) -> Result<ExitCode> {
    let m = map(request.map)?;
    let from = start(&m, request.from)?;
    let sim = Simulator::new(&m, profile, rule).map_err(|e| anyhow!("{e}"))?;
    let result = sim
        .run(&program.symbols, from, request.to)
        .map_err(|e| anyhow!("{e}"))?;
    if let Some(out) = request.render {
        let png = render::preview_png(&m, &result.poses()).map_err(|e| anyhow!("{e}"))?;
        std::fs::write(out, png).with_context(|| format!("cannot write {}", out.display()))?;
        if !request.json {
            eprintln!("{}: the map with the robot's path", out.display());
        }
    }
    if request.json {
        println!("{}", serde_json::to_string(&result)?);
    } else {
        println!("{} on {} ({}):", program.to_arrows(), m.name, m.title);
        for (i, step) in result.steps.iter().enumerate() {
            let symbol = program.symbols[i];
            println!(
                "{:>3}. {} {:<14} → x {:6.1} cm, y {:6.1} cm, facing {:6.1}°, energy used {:>5}{}",
                i + 1,
                symbol.arrow(),
                symbol.id(),
                step.pose.x,
                step.pose.y,
                step.pose.theta_deg,
                step.energy_used,
                step.location
                    .as_deref()
                    .map(|l| format!("  at {l}"))
                    .unwrap_or_default()
            );
        }
        let verdict = match result.verdict {
            Verdict::ReachedTarget => {
                format!("reached {}", result.reached.as_deref().unwrap_or_default())
            }
            Verdict::FinishedElsewhere => match &result.reached {
                Some(l) => format!("finished at {l}"),
                None => "finished between places".to_string(),
            },
            Verdict::OutOfEnergy => "out of energy".to_string(),
            Verdict::LeftMap => "left the map".to_string(),
        };
        println!(
            "{verdict}: energy used {} of {} ({} left)",
            result.energy_used, rule.capacity, result.energy_left
        );
        if let Some(to) = request.to {
            let planner = Planner::new(sim);
            let feedback = planner
                .feedback(&program.symbols, from, to)
                .map_err(|e| anyhow!("{e}"))?;
            println!("{}", feedback.message);
        }
    }
    Ok(verdict_code(&result))
}

/// `hpl plan`.
pub fn plan(
    spec: &str,
    from: Option<&str>,
    to: &str,
    fewest_steps: bool,
    profile: &RobotProfile,
    rule: &EnergyRule,
    json: bool,
) -> Result<ExitCode> {
    let m = map(spec)?;
    let from_pose = start(&m, from)?;
    let objective = if fewest_steps {
        Objective::FewestSteps
    } else {
        Objective::LeastEnergy
    };
    let planner = Planner::from_map(&m, profile, rule).map_err(|e| anyhow!("{e}"))?;
    let Some(best) = planner
        .plan(from_pose, to, objective)
        .map_err(|e| anyhow!("{e}"))?
    else {
        if json {
            println!(
                "{}",
                json!({"program": null, "energy": null, "steps": null, "target": to})
            );
        }
        eprintln!(
            "hpl: {to} cannot be reached on {} with the energy the robot has",
            m.name
        );
        return Ok(ExitCode::from(5));
    };
    if json {
        println!("{}", serde_json::to_string(&best)?);
    } else {
        println!(
            "{}  ({} steps, energy {} of {})",
            best.program.to_arrows(),
            best.steps,
            best.energy,
            rule.capacity
        );
        println!("{}", best.program);
    }
    Ok(ExitCode::SUCCESS)
}

/// `hpl tasks list`.
pub fn tasks_list(json: bool) -> Result<ExitCode> {
    let tasks = hpl_playground::tasks::all().map_err(|e| anyhow!("{e}"))?;
    if json {
        println!("{}", serde_json::to_string(&tasks)?);
    } else {
        for (i, t) in tasks.iter().enumerate() {
            println!("{:>2}. {:<18} {:<9} {}", i + 1, t.id, t.map, t.title);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `hpl tasks show`.
pub fn tasks_show(id: &str, json: bool) -> Result<ExitCode> {
    let t = hpl_playground::tasks::find(id).map_err(|e| anyhow!("{e}"))?;
    if json {
        println!("{}", serde_json::to_string(&t)?);
    } else {
        println!("{} — {}", t.id, t.title);
        println!("For the child: {}", t.text);
        println!(
            "Map {}, from {} facing {}°, success: {}.",
            t.map,
            t.from,
            t.heading_deg,
            t.rule_text()
        );
        let format = match t.format {
            hpl_playground::tasks::Format::Sheet => "one sheet",
            hpl_playground::tasks::Format::Cards => "cards",
            hpl_playground::tasks::Format::Either => "a sheet or cards",
        };
        println!("Write it on {format}.");
        println!("For the teacher: {}", t.teacher);
    }
    Ok(ExitCode::SUCCESS)
}

/// `hpl tasks check`, and `hpl run --task` without a robot: the run on the task's map, then
/// the verdict. Exit 0 when the task is passed, 6 when not.
pub fn tasks_check(
    id: &str,
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    render: Option<&Path>,
    json: bool,
) -> Result<ExitCode> {
    let t = hpl_playground::tasks::find(id).map_err(|e| anyhow!("{e}"))?;
    let check = t
        .check(&program.symbols, profile, rule)
        .map_err(|e| anyhow!("{e}"))?;
    if let Some(out) = render {
        let m = t.load_map().map_err(|e| anyhow!("{e}"))?;
        let start = t.start(&m).map_err(|e| anyhow!("{e}"))?;
        let run = Simulator::new(&m, profile, rule)
            .and_then(|s| s.run(&program.symbols, start, Some(&t.to)))
            .map_err(|e| anyhow!("{e}"))?;
        let png = render::preview_png(&m, &run.poses()).map_err(|e| anyhow!("{e}"))?;
        std::fs::write(out, png).with_context(|| format!("cannot write {}", out.display()))?;
    }
    if json {
        println!("{}", serde_json::to_string(&check)?);
    } else {
        println!("{}: {}", t.title, program.to_arrows());
        println!(
            "{} — energy used {}{}",
            if check.passed { "passed" } else { "not yet" },
            check.energy_used,
            check
                .best_energy
                .map(|b| format!(" (the best possible: {b})"))
                .unwrap_or_default()
        );
        println!("{}", check.message);
    }
    Ok(if check.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(6)
    })
}
