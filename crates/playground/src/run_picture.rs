//! The picture of one run, for a child and a teacher: the map with the robot's path, the
//! number of every step where it ended, a mark where the run ended and why, a legend, and the
//! energy left drawn as the robot's eight circle LEDs.
//!
//! The words (legend entries, the caption of the energy bar) come in a [`RunLegend`], so the
//! picture is drawn in the class's language by whoever has the catalogue (`hpl-words`); nothing
//! here is written in one language.

use crate::map::Map;
use crate::render::{self, RenderError};
use crate::sim::{SimResult, Verdict};
use hpl_core::{EnergyRule, energy::TopColour};
use hpl_print::{Canvas, Rect};
use image::{Rgb, RgbImage};
use std::collections::BTreeMap;

/// The words of the picture, in one language.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunLegend {
    /// The start marker ("start").
    pub start: String,
    /// The end marker ("end").
    pub end: String,
    /// The path ("the robot's path").
    pub path: String,
    /// The numbered discs ("step").
    pub step: String,
    /// The mark where the robot left the map ("the robot left the map here").
    pub left_map: String,
    /// The mark where the energy ran out ("the energy ran out here").
    pub out_of_energy: String,
    /// The caption of the energy bar ("energy left").
    pub energy: String,
    /// The places' names by location identifier (the identifier stands in where one is
    /// missing).
    pub places: BTreeMap<String, String>,
}

const START: Rgb<u8> = Rgb([20, 150, 40]);
const END: Rgb<u8> = Rgb([30, 60, 200]);
const PATH: Rgb<u8> = Rgb([220, 20, 20]);
const STOP: Rgb<u8> = Rgb([200, 0, 0]);
const INK: Rgb<u8> = Rgb([20, 20, 20]);
const PAPER: Rgb<u8> = Rgb([255, 255, 255]);
const UNLIT: Rgb<u8> = Rgb([215, 215, 215]);
/// Height of the panel under the map (legend and energy bar), cm at the preview's scale.
const PANEL_CM: f64 = 9.0;
/// Size of the text in the panel and of the step numbers, cm at the preview's scale.
const TEXT_CM: f64 = 1.9;
/// Radius of a step number's disc, cm at the preview's scale.
const STEP_DISC_CM: f64 = 1.5;

/// The steps that end at one place (within 1 cm), as one label: `3`, `3,4`, `3–6`.
fn step_labels(run: &SimResult) -> Vec<((f64, f64), String)> {
    let mut groups: Vec<((f64, f64), Vec<usize>)> = Vec::new();
    for (i, step) in run.steps.iter().enumerate() {
        let at = (step.pose.x, step.pose.y);
        match groups.last_mut() {
            Some((place, steps)) if (place.0 - at.0).hypot(place.1 - at.1) < 1.0 => {
                steps.push(i + 1)
            }
            _ => groups.push((at, vec![i + 1])),
        }
    }
    groups
        .into_iter()
        .map(|(at, steps)| {
            let label = match steps.as_slice() {
                [one] => one.to_string(),
                [a, b] => format!("{a},{b}"),
                [a, .., z] => format!("{a}–{z}"),
                [] => String::new(),
            };
            (at, label)
        })
        .collect()
}

/// The colour of the top LED with `energy` left.
fn top_colour(rule: &EnergyRule, energy: i32) -> Rgb<u8> {
    match rule.top_colour(energy) {
        TopColour::Green => Rgb([40, 170, 60]),
        TopColour::Yellow => Rgb([230, 180, 0]),
        TopColour::Red => Rgb([210, 30, 30]),
    }
}

/// An X of two thick strokes centred on `at`.
fn cross(canvas: &mut Canvas<Rgb<u8>>, at: (f64, f64), half_cm: f64, colour: Rgb<u8>) {
    let brush: Vec<(f32, f32)> = (-2..=2)
        .flat_map(|dx| (-1..=1).map(move |dy| (dx as f32 / 2.0, dy as f32)))
        .collect();
    let (x, y) = at;
    canvas.line(
        (x - half_cm, y - half_cm),
        (x + half_cm, y + half_cm),
        &brush,
        colour,
    );
    canvas.line(
        (x - half_cm, y + half_cm),
        (x + half_cm, y - half_cm),
        &brush,
        colour,
    );
}

/// The run on its map, with step numbers, the end mark, a legend and the energy bar.
///
/// # Errors
/// As [`render::preview_image`].
pub fn run_image(
    map: &Map,
    run: &SimResult,
    rule: &EnergyRule,
    legend: &RunLegend,
) -> Result<RgbImage, RenderError> {
    let scene = render::preview_image(map, &run.poses(), &legend.places)?;
    let s = render::PREVIEW_PX_PER_CM;
    let (w_cm, map_h_cm) = (f64::from(scene.width()) / s, f64::from(scene.height()) / s);
    let width_cm = w_cm.max(60.0);
    let mut canvas = Canvas::new(width_cm, map_h_cm + PANEL_CM, s, PAPER)?;
    image::imageops::replace(canvas.image_mut(), &scene, 0, 0);
    let at = |x: f64, y: f64| (x, map_h_cm - y);

    for ((x, y), label) in step_labels(run) {
        let (cx, cy) = at(x, y);
        // Above and to the left of the end pose, so the disc does not hide the path's end.
        let centre = (cx - 1.6, cy - 1.6);
        canvas.disc(centre, STEP_DISC_CM, PAPER);
        canvas.ring(centre, STEP_DISC_CM, 2, INK);
        let (tw, th) = canvas.text_size_cm(TEXT_CM * 0.8, &label);
        canvas.text(
            (centre.0 - tw / 2.0, centre.1 - th / 2.0),
            TEXT_CM * 0.8,
            &label,
            INK,
        );
    }
    let end = (run.pose.x, run.pose.y);
    let stop_words = match run.verdict {
        Verdict::LeftMap => Some(&legend.left_map),
        Verdict::OutOfEnergy => Some(&legend.out_of_energy),
        Verdict::ReachedTarget | Verdict::FinishedElsewhere => None,
    };
    if stop_words.is_some() {
        cross(&mut canvas, at(end.0, end.1), 1.6, STOP);
    }

    // The panel: a legend row, then the energy bar.
    let top = map_h_cm + 0.8;
    let mut x = 1.0;
    let entry = |canvas: &mut Canvas<Rgb<u8>>, x: &mut f64, words: &str| {
        canvas.text((*x + 2.4, top), TEXT_CM, words, INK);
        *x += 2.4 + canvas.text_size_cm(TEXT_CM, words).0 + 1.6;
    };
    let mid = top + TEXT_CM * 0.55;
    canvas.disc((x + 0.9, mid), 0.9, START);
    entry(&mut canvas, &mut x, &legend.start);
    canvas.disc((x + 0.9, mid), 0.9, END);
    entry(&mut canvas, &mut x, &legend.end);
    canvas.line(
        (x, mid),
        (x + 2.0, mid),
        &[(0.0, 0.0), (0.0, 1.0), (0.0, -1.0)],
        PATH,
    );
    entry(&mut canvas, &mut x, &legend.path);
    canvas.disc((x + 0.9, mid), 0.9, PAPER);
    canvas.ring((x + 0.9, mid), 0.9, 2, INK);
    entry(&mut canvas, &mut x, &legend.step);
    if let Some(words) = stop_words {
        cross(&mut canvas, (x + 0.9, mid), 0.8, STOP);
        entry(&mut canvas, &mut x, words);
    }

    let bar_top = top + TEXT_CM + 1.6;
    canvas.text((1.0, bar_top), TEXT_CM, &legend.energy, INK);
    let bar_x = 2.0 + canvas.text_size_cm(TEXT_CM, &legend.energy).0;
    let lit = rule.circle_lit(run.energy_left);
    let colour = top_colour(rule, run.energy_left);
    let cell = 3.0;
    for i in 0..8 {
        let x0 = bar_x + f64::from(i) * (cell + 0.4);
        let fill = if i < lit { colour } else { UNLIT };
        canvas.fill_rect(Rect::new(x0, bar_top, cell, TEXT_CM * 1.2), fill);
    }
    Ok(canvas.into_image())
}

/// The run picture as PNG bytes (see [`run_image`]).
///
/// # Errors
/// As [`run_image`], and [`RenderError::Encode`].
pub fn run_png(
    map: &Map,
    run: &SimResult,
    rule: &EnergyRule,
    legend: &RunLegend,
) -> Result<Vec<u8>, RenderError> {
    hpl_print::png::encode(&run_image(map, run, rule, legend)?, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Simulator;
    use hpl_core::{Program, RobotProfile};

    fn legend() -> RunLegend {
        RunLegend {
            start: "start".into(),
            end: "end".into(),
            path: "path".into(),
            step: "step".into(),
            left_map: "left the map here".into(),
            out_of_energy: "energy ran out here".into(),
            energy: "energy left".into(),
            places: BTreeMap::new(),
        }
    }

    fn run(map: &str, program: &str) -> (Map, SimResult) {
        let map = Map::builtin(map).unwrap();
        let sim = Simulator::new(&map, &RobotProfile::default(), &EnergyRule::default()).unwrap();
        let program: Program = program.parse().unwrap();
        let res = sim.run(&program.symbols, map.start_pose(), None).unwrap();
        (map, res)
    }

    #[test]
    fn steps_that_end_in_one_place_share_a_label() {
        let (_, res) = run(
            "grid",
            "up rotate_left rotate_left rotate_left rotate_left up",
        );
        let labels: Vec<String> = step_labels(&res).into_iter().map(|(_, l)| l).collect();
        assert_eq!(labels, ["1–5", "6"]);
        let (_, res) = run("grid", "up rotate_left up");
        let labels: Vec<String> = step_labels(&res).into_iter().map(|(_, l)| l).collect();
        assert_eq!(labels, ["1,2", "3"]);
    }

    #[test]
    fn the_picture_has_the_panel_the_cross_and_the_lit_cells() {
        let (map, res) = run("grid", "up up up");
        let rule = EnergyRule::default();
        let img = run_image(&map, &res, &rule, &legend()).unwrap();
        let preview = render::preview_image(&map, &res.poses(), &BTreeMap::new()).unwrap();
        assert_eq!(
            img.height() as f64,
            f64::from(preview.height()) + PANEL_CM * 8.0
        );
        let lit = rule.circle_lit(res.energy_left);
        assert!(lit > 0 && lit < 8, "{lit}");
        // The bar's cells: the first is lit in the top LED's colour, the last is not.
        let colour = top_colour(&rule, res.energy_left);
        let count = |c: Rgb<u8>| img.pixels().filter(|p| **p == c).count();
        assert!(count(colour) > 0);
        assert!(count(UNLIT) > 0);
        assert_eq!(count(STOP), 0, "no cross on a run that completed");

        let (map, off) = run("grid", "down down");
        assert_eq!(off.verdict, Verdict::LeftMap);
        let img = run_image(&map, &off, &rule, &legend()).unwrap();
        assert!(img.pixels().filter(|p| **p == STOP).count() > 50);
    }
}
