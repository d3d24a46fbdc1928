//! Progress over time as a picture for the teacher: for one task, each group's runs as dots
//! along the lesson (minutes since the task's first run in the class) against the energy they
//! used, joined in the order they ran, filled where the run passed the task, with the least
//! energy possible as a dashed line. Drawn as inline SVG by the server, so the page needs no
//! script and nothing from the internet.

use maud::{Markup, html};

/// One run of a group on the task.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Minutes since the task's first run in the class.
    pub minutes: f64,
    /// Energy the run used.
    pub energy: i64,
    /// Whether it passed the task.
    pub passed: bool,
}

/// A group's runs, in the order they ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The group's name.
    pub name: String,
    /// Its colour, `#rrggbb`.
    pub colour: String,
    /// Its runs.
    pub runs: Vec<Run>,
}

/// The words on the chart, in the class's language.
#[derive(Debug, Clone)]
pub struct Labels {
    /// The chart's title (the task's name).
    pub title: String,
    /// The horizontal axis ("minutes").
    pub minutes: String,
    /// The vertical axis ("energy used").
    pub energy: String,
    /// The dashed line ("least energy possible").
    pub best: String,
}

const WIDTH: f64 = 640.0;
const HEIGHT: f64 = 240.0;
const LEFT: f64 = 56.0;
const RIGHT: f64 = 16.0;
const TOP: f64 = 28.0;
const BOTTOM: f64 = 40.0;

/// Where a run is drawn, in the SVG's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// The last minute on the horizontal axis.
    pub minutes: f64,
    /// The top of the vertical axis.
    pub energy: f64,
}

impl Scale {
    /// A scale that holds every run and the best energy, with a margin above.
    pub fn fitting(series: &[Series], best: Option<i64>) -> Scale {
        let runs = series.iter().flat_map(|s| &s.runs);
        let minutes = runs.clone().map(|r| r.minutes).fold(0.0, f64::max);
        let energy = runs.map(|r| r.energy).chain(best).max().unwrap_or(0).max(1);
        Scale {
            // At least five minutes across, so a first run does not sit on the right edge.
            minutes: nice_ceiling(minutes.max(5.0)),
            energy: nice_ceiling(energy as f64 * 1.1),
        }
    }

    /// The point of `minutes` and `energy`.
    pub fn point(&self, minutes: f64, energy: i64) -> (f64, f64) {
        let x = LEFT + (WIDTH - LEFT - RIGHT) * (minutes / self.minutes).clamp(0.0, 1.0);
        let y = HEIGHT
            - BOTTOM
            - (HEIGHT - TOP - BOTTOM) * (energy as f64 / self.energy).clamp(0.0, 1.0);
        (x, y)
    }
}

/// The smallest 1, 2 or 5 times a power of ten at or above `v`: axis ends people can read.
fn nice_ceiling(v: f64) -> f64 {
    let power = 10f64.powf(v.max(1.0).log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&c| c >= v)
        .unwrap_or(10.0 * power)
}

fn fmt(v: f64) -> String {
    format!("{v:.1}")
}

/// The chart of one task; nothing when no group has run it.
pub fn task_chart(series: &[Series], best: Option<i64>, labels: &Labels) -> Markup {
    if series.iter().all(|s| s.runs.is_empty()) {
        return html! {};
    }
    let scale = Scale::fitting(series, best);
    let (x0, y0) = scale.point(0.0, 0);
    let (x1, y1) = scale.point(scale.minutes, scale.energy as i64);
    let energy_ticks = [0.0, 0.5, 1.0].map(|f| (scale.energy * f) as i64);
    let minute_ticks = [0.0, 0.5, 1.0].map(|f| scale.minutes * f);
    html! {
        figure.chart {
            svg viewBox={ "0 0 " (WIDTH) " " (HEIGHT) } role="img" aria-label=(labels.title)
                xmlns="http://www.w3.org/2000/svg" {
                text x=(fmt(LEFT)) y="18" class="chart-title" { (labels.title) }
                line.axis x1=(fmt(x0)) y1=(fmt(y0)) x2=(fmt(x1)) y2=(fmt(y0)) {}
                line.axis x1=(fmt(x0)) y1=(fmt(y0)) x2=(fmt(x0)) y2=(fmt(y1)) {}
                @for e in energy_ticks {
                    @let (_, y) = scale.point(0.0, e);
                    text x=(fmt(x0 - 6.0)) y=(fmt(y + 4.0)) text-anchor="end" { (e) }
                }
                @for m in minute_ticks {
                    @let (x, _) = scale.point(m, 0);
                    text x=(fmt(x)) y=(fmt(y0 + 16.0)) text-anchor="middle" { (m) }
                }
                text x=(fmt((x0 + x1) / 2.0)) y=(fmt(HEIGHT - 6.0)) text-anchor="middle" {
                    (labels.minutes)
                }
                text x="12" y=(fmt((y0 + y1) / 2.0)) text-anchor="middle"
                    transform={ "rotate(-90 12 " (fmt((y0 + y1) / 2.0)) ")" } { (labels.energy) }
                @if let Some(best) = best {
                    @let (_, y) = scale.point(0.0, best);
                    line.best x1=(fmt(x0)) y1=(fmt(y)) x2=(fmt(x1)) y2=(fmt(y))
                        stroke-dasharray="6 4" {}
                    text x=(fmt(x1)) y=(fmt(y - 4.0)) text-anchor="end" { (labels.best) }
                }
                @for s in series.iter().filter(|s| !s.runs.is_empty()) {
                    g.series stroke=(s.colour) {
                        title { (s.name) }
                        polyline fill="none" stroke-width="2" points={
                            @for r in &s.runs {
                                @let (x, y) = scale.point(r.minutes, r.energy);
                                (fmt(x)) "," (fmt(y)) " "
                            }
                        } {}
                        @for r in &s.runs {
                            @let (x, y) = scale.point(r.minutes, r.energy);
                            circle cx=(fmt(x)) cy=(fmt(y)) r="5" stroke-width="2"
                                fill=(if r.passed { s.colour.as_str() } else { "#ffffff" }) {}
                        }
                    }
                }
            }
            figcaption {
                @for s in series.iter().filter(|s| !s.runs.is_empty()) {
                    span.legend { span.swatch style={ "background:" (s.colour) } {} (s.name) }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels() -> Labels {
        Labels {
            title: "First steps".into(),
            minutes: "minutes".into(),
            energy: "energy used".into(),
            best: "least energy possible".into(),
        }
    }

    fn run(minutes: f64, energy: i64, passed: bool) -> Run {
        Run {
            minutes,
            energy,
            passed,
        }
    }

    #[test]
    fn axis_ends_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_ceiling(0.5), 1.0);
        assert_eq!(nice_ceiling(1.0), 1.0);
        assert_eq!(nice_ceiling(1.1), 2.0);
        assert_eq!(nice_ceiling(3.0), 5.0);
        assert_eq!(nice_ceiling(5001.0), 10000.0);
        assert_eq!(nice_ceiling(6050.0), 10000.0);
        assert_eq!(nice_ceiling(1999.0), 2000.0);
    }

    #[test]
    fn runs_sit_inside_the_axes_and_lower_energy_is_lower_on_the_chart() {
        let series = vec![Series {
            name: "Red".into(),
            colour: "#d62728".into(),
            runs: vec![run(0.0, 6000, false), run(7.5, 5400, true)],
        }];
        let scale = Scale::fitting(&series, Some(5200));
        assert_eq!(scale.minutes, 10.0);
        assert_eq!(scale.energy, 10000.0);
        let (xa, ya) = scale.point(0.0, 6000);
        let (xb, yb) = scale.point(7.5, 5400);
        assert_eq!(xa, LEFT);
        assert!(xb > xa && xb < WIDTH - RIGHT);
        assert!(yb > ya, "less energy is drawn lower");
        assert!(ya > TOP && yb < HEIGHT - BOTTOM);
    }

    #[test]
    fn a_passed_run_is_filled_and_a_failed_one_hollow() {
        let series = vec![Series {
            name: "Blue".into(),
            colour: "#1f77b4".into(),
            runs: vec![run(1.0, 3000, false), run(4.0, 2500, true)],
        }];
        let svg = task_chart(&series, Some(2400), &labels()).into_string();
        assert_eq!(svg.matches("<circle").count(), 2);
        assert_eq!(svg.matches("fill=\"#1f77b4\"").count(), 1);
        assert_eq!(svg.matches("fill=\"#ffffff\"").count(), 1);
        assert!(svg.contains("stroke-dasharray"), "the best energy is drawn");
        assert!(svg.contains("Blue"));
    }

    #[test]
    fn a_task_no_group_ran_has_no_chart() {
        let series = vec![Series {
            name: "Red".into(),
            colour: "#d62728".into(),
            runs: Vec::new(),
        }];
        assert!(
            task_chart(&series, Some(100), &labels())
                .into_string()
                .is_empty()
        );
        assert!(task_chart(&[], None, &labels()).into_string().is_empty());
    }

    #[test]
    fn names_are_escaped() {
        let series = vec![Series {
            name: "<script>".into(),
            colour: "#d62728".into(),
            runs: vec![run(0.0, 10, true)],
        }];
        let svg = task_chart(&series, None, &labels()).into_string();
        assert!(!svg.contains("<script>"));
        assert!(svg.contains("&lt;script&gt;"));
    }
}
