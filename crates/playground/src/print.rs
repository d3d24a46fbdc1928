//! Printed materials of the tasks: a task card for the children (A5: the story, a small map
//! with the start and the goal, the rules) and the teacher's answer key (A4), laid out from
//! words the caller gives (a language's texts) so that nothing here is English.

use crate::map::Map;
use crate::render::{MapStyle, RenderError, map_drawing};
use hpl_core::motion::Pose;
use hpl_print::Rect;
use hpl_print::cards::{A4_CM, A5_CM};
use hpl_print::drawing::{Cap, Drawing, Paint, Path, text_width_cm, wrap};
use std::sync::Arc;

/// The words of one task card.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskCardWords {
    /// Small, above the title: "Task 8".
    pub number: String,
    /// The task's title.
    pub title: String,
    /// What the child reads.
    pub story: String,
    /// Where the robot starts and which way it faces.
    pub start: String,
    /// Where it must go.
    pub goal: String,
    /// The other rules of success, one line each (a budget, a number of arrows, …).
    pub rules: Vec<String>,
    /// On what to write the program.
    pub write_on: String,
    /// The names printed beside the start and the goal on the small map.
    pub start_name: String,
    /// See [`start_name`](Self::start_name).
    pub goal_name: String,
}

/// Grey of small print.
const SMALL_GREY: f64 = 0.3;

/// The bare ground of `map` (no names), for the small maps of task cards.
///
/// # Errors
/// [`RenderError::BadSize`] for a map without a positive size.
pub fn thumbnail_ground(map: &Map) -> Result<Arc<Drawing>, RenderError> {
    let style = MapStyle {
        no_names: true,
        ..MapStyle::default()
    };
    Ok(Arc::new(map_drawing(map, &style, &[])?))
}

/// A task card (A5 landscape, [`A5_CM`]): the story and the rules on the left, `ground` (the
/// bare map, [`thumbnail_ground`]) small on the right with the start (a disc with the heading)
/// and the goal (a ring round a dot) marked and named.
///
/// # Errors
/// [`RenderError::TextDoesNotFit`] when a text is too long for the card.
pub fn task_card(
    map: &Map,
    ground: &Arc<Drawing>,
    start: Pose,
    goal: (f64, f64),
    words: &TaskCardWords,
) -> Result<Drawing, RenderError> {
    let (w, h) = A5_CM;
    let m = 1.0;
    let mut card = Drawing::new(w, h)?;
    card.stroke(
        Path::rounded_rect(Rect::new(0.4, 0.4, w - 0.8, h - 0.8), 0.5),
        0.03,
        0.45,
        Cap::Butt,
    );
    card.text((m, m - 0.1), 0.4, &words.number, SMALL_GREY);
    card.text_caps((m, m + 0.55), 0.6, &words.title, 0.0);
    // The small map on the right.
    let room = Rect::new(w / 2.0 + 0.3, m + 1.6, w / 2.0 - m - 0.3, h - 2.0 * m - 2.2);
    let (mw, mh) = (map.width(), map.height());
    let scale = (room.width() / mw).min(room.height() / mh);
    let at = (room.x0 + (room.width() - mw * scale) / 2.0, room.y0);
    let frame = Rect::new(at.0, at.1, mw * scale, mh * scale);
    card.place_scaled(ground.clone(), at, scale, frame);
    card.stroke(Path::rect(frame), 0.03, 0.0, Cap::Butt);
    let to_card = |x: f64, y: f64| (at.0 + x * scale, at.1 + (mh - y) * scale);
    let s = to_card(start.x, start.y);
    let g = to_card(goal.0, goal.1);
    // The goal: a white ring round a black dot; the start: a black disc with a white heading.
    card.fill(Path::circle(g, 0.42), Paint::Grey(1.0));
    card.stroke(Path::circle(g, 0.32), 0.1, 0.0, Cap::Butt);
    card.fill(Path::circle(g, 0.1), Paint::Grey(0.0));
    card.fill(Path::circle(s, 0.35), Paint::Grey(0.0));
    let (c, sn) = (start.theta.cos(), -start.theta.sin());
    let tip = (s.0 + 0.3 * c, s.1 + 0.3 * sn);
    let back = |side: f64| {
        (
            s.0 - 0.15 * c - side * 0.17 * sn,
            s.1 - 0.15 * sn + side * 0.17 * c,
        )
    };
    card.fill(
        Path::polygon(&[tip, back(1.0), back(-1.0)]),
        Paint::Grey(1.0),
    );
    let name_size = 0.32;
    for (p, name) in [(s, &words.start_name), (g, &words.goal_name)] {
        let tw = text_width_cm(name_size, name);
        let x = (p.0 + 0.5).min(frame.x1 - tw - 0.1).max(frame.x0 + 0.1);
        let y = (p.1 - name_size - 0.45).max(frame.y0 + 0.1);
        let plate = Rect::new(x - 0.08, y - 0.04, tw + 0.16, name_size + 0.08);
        card.fill(Path::rect(plate), Paint::Grey(1.0));
        card.text((x, y), name_size, name, 0.0);
    }
    // The words on the left.
    let left = Rect::new(m, m + 1.6, w / 2.0 - m - 0.2, h - 2.0 * m - 1.6);
    let mut y = left.y0;
    let story = card.text_in_box(
        Rect::new(left.x0, y, left.width(), left.y1 - y),
        0.5,
        &words.story,
        0.0,
    )?;
    y += story + 0.5;
    let mut lines = vec![words.start.clone(), words.goal.clone()];
    lines.extend(words.rules.iter().cloned());
    for line in &lines {
        let used = card.text_in_box(
            Rect::new(left.x0, y, left.width(), left.y1 - y),
            0.42,
            line,
            0.0,
        )?;
        y += used + 0.2;
    }
    card.text_in_box(
        Rect::new(left.x0, (y + 0.2).max(left.y1 - 1.0), left.width(), 1.0),
        0.4,
        &words.write_on,
        SMALL_GREY,
    )?;
    Ok(card)
}

/// One row of the answer key.
#[derive(Debug, Clone, PartialEq)]
pub struct AnswerRow {
    /// The task's number.
    pub number: String,
    /// The task's title.
    pub title: String,
    /// Its map, start and goal, one line.
    pub route: String,
    /// A program that passes it, as arrows.
    pub program: String,
    /// Its energy and steps, one line.
    pub cost: String,
    /// The note for the teacher.
    pub note: String,
}

/// The answer key: `title` and `headings` (number, task, program, cost) on every A4 page, then
/// one row per task, as many pages as needed.
///
/// # Errors
/// [`RenderError::TextDoesNotFit`] when one row alone is higher than a page.
pub fn answer_key(
    title: &str,
    headings: [&str; 4],
    rows: &[AnswerRow],
) -> Result<Vec<Drawing>, RenderError> {
    let (w, h) = A4_CM;
    let m = 1.5;
    // Columns: number, task (title, route, note), program, cost.
    let cols = [m, m + 1.0, m + 8.6, w - m - 3.4];
    let widths = [0.9, 7.4, cols[3] - cols[2] - 0.3, 3.4];
    let size = 0.36;
    let arrows = 0.55;
    let row_height = |r: &AnswerRow| -> Result<f64, RenderError> {
        let task = wrap(&r.title, 0.42, widths[1])?.len() as f64 * 0.42 * 1.2
            + wrap(&r.route, size, widths[1])?.len() as f64 * size * 1.2
            + wrap(&r.note, 0.3, widths[1])?.len() as f64 * 0.3 * 1.2;
        let program = wrap(&r.program, arrows, widths[2])?.len() as f64 * arrows * 1.2;
        let cost = wrap(&r.cost, size, widths[3])?.len() as f64 * size * 1.2;
        Ok(task.max(program).max(cost) + 0.5)
    };
    let new_page = || -> Result<(Drawing, f64), RenderError> {
        let mut page = Drawing::new(w, h)?;
        page.text_caps((m, m), 0.55, title, 0.0);
        let y = m + 1.2;
        for (i, head) in headings.iter().enumerate() {
            page.text((cols[i], y), size, head, SMALL_GREY);
        }
        page.line((m, y + 0.6), (w - m, y + 0.6), 0.03, 0.0);
        Ok((page, y + 0.9))
    };
    let mut pages = Vec::new();
    let (mut page, mut y) = new_page()?;
    for r in rows {
        let rh = row_height(r)?;
        if y + rh > h - m {
            if rh > h - 2.0 * m - 2.1 {
                return Err(RenderError::TextDoesNotFit {
                    text: r.note.clone(),
                    w_cm: widths[1],
                    h_cm: h - 2.0 * m,
                    size_cm: 0.3,
                });
            }
            pages.push(page);
            (page, y) = new_page()?;
        }
        let bottom = y + rh;
        let room = |x: f64, width: f64, top: f64| Rect::new(x, top, width, bottom - top);
        page.text((cols[0], y), 0.42, &r.number, 0.0);
        let mut ty = y;
        ty += page.text_in_box(room(cols[1], widths[1], ty), 0.42, &r.title, 0.0)?;
        ty += page.text_in_box(room(cols[1], widths[1], ty), size, &r.route, 0.0)?;
        page.text_in_box(room(cols[1], widths[1], ty + 0.1), 0.3, &r.note, SMALL_GREY)?;
        page.text_in_box(room(cols[2], widths[2], y), arrows, &r.program, 0.0)?;
        page.text_in_box(room(cols[3], widths[3], y), size, &r.cost, 0.0)?;
        page.line((m, bottom - 0.2), (w - m, bottom - 0.2), 0.02, 0.6);
        y = bottom;
    }
    pages.push(page);
    Ok(pages)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words() -> TaskCardWords {
        TaskCardWords {
            number: "Task 8".into(),
            title: "Geneva to Bern".into(),
            story: "The robot is in Geneva. Bring it to Bern.".into(),
            start: "Start: Genève, facing north".into(),
            goal: "Goal: Bern".into(),
            rules: vec!["Energy: at most 12 500".into()],
            write_on: "Write it on one sheet.".into(),
            start_name: "Genève".into(),
            goal_name: "Bern".into(),
        }
    }

    #[test]
    fn a_task_card_marks_start_and_goal_on_its_map() {
        let map = Map::builtin("justhink").unwrap();
        let ground = thumbnail_ground(&map).unwrap();
        let start = map.pose_at("geneve").unwrap();
        let bern = map.location("bern").unwrap();
        let card = task_card(&map, &ground, start, (bern.x, bern.y), &words()).unwrap();
        assert_eq!(card.size_cm(), A5_CM);
        let img = hpl_print::raster::render(&card, 30.0).unwrap();
        let ink = |x0: f64, x1: f64| {
            let mut n = 0;
            for y in 0..img.height() {
                for x in (x0 * 30.0) as u32..(x1 * 30.0) as u32 {
                    n += usize::from(img.get_pixel(x, y).0[0] < 128);
                }
            }
            n
        };
        assert!(ink(1.0, 10.0) > 2000, "the words");
        assert!(ink(10.8, 20.0) > 20_000, "the map");
        let long = TaskCardWords {
            story: "word ".repeat(200),
            ..words()
        };
        assert!(task_card(&map, &ground, start, (bern.x, bern.y), &long).is_err());
    }

    #[test]
    fn the_answer_key_runs_onto_more_pages() {
        let row = AnswerRow {
            number: "8".into(),
            title: "Geneva to Bern".into(),
            route: "justhink: Genève → Bern".into(),
            program: "↑ ↑ ↑".into(),
            cost: "energy 3100, 3 steps".into(),
            note: "Three steps north.".into(),
        };
        let one = answer_key(
            "Answers",
            ["#", "task", "program", "energy"],
            std::slice::from_ref(&row),
        )
        .unwrap();
        assert_eq!(one.len(), 1);
        let many = answer_key(
            "Answers",
            ["#", "task", "program", "energy"],
            &vec![row; 30],
        )
        .unwrap();
        assert!(many.len() >= 2, "{}", many.len());
    }
}
