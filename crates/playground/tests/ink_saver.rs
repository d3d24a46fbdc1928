//! The ink saver measured through the simulator's ground sensor: the justhink map printed with
//! its dark ground hatched, drawn finely, averaged over the sensor's spot
//! ([`render::sensed_ground`]) and read through the playground's sensor model, reads as dark as
//! the solid print less at most [`render::INK_SAVER_LOSS`] sixteenths, on every dark point,
//! while it inks far less of the sheet.
//!
//! `cargo test -p hpl-playground --test ink_saver -- --nocapture` prints the figures that
//! docs/measurements.md quotes.

use hpl_core::EnergyRule;
use hpl_playground::Map;
use hpl_playground::render::{self, INK_SAVER_LOSS, MapStyle, SENSOR_SPOT_SD_CM};

/// Mean ink of a grey image, 0 (white) … 1 (solid black).
fn ink(image: &image::GrayImage) -> f64 {
    let sum: u64 = image.pixels().map(|p| u64::from(255 - p.0[0])).sum();
    sum as f64 / (255.0 * image.pixels().len() as f64)
}

#[test]
fn the_hatched_ground_reads_dark_and_saves_ink() {
    let map = Map::builtin("justhink").unwrap();
    let rule = EnergyRule::default();
    let style = |ink_saver| MapStyle {
        ink_saver,
        no_names: true,
        ..MapStyle::default()
    };
    let solid = render::map_drawing(&map, &style(false), &[]).unwrap();
    let hatched = render::map_drawing(&map, &style(true), &[]).unwrap();
    let seen_solid = render::sensed_ground(&map, &solid, SENSOR_SPOT_SD_CM).unwrap();
    let seen_hatched = render::sensed_ground(&map, &hatched, SENSOR_SPOT_SD_CM).unwrap();

    // Every point on a 1 cm lattice whose ground is dark (the grass, 0.8) for 1.5 cm round it,
    // so that the spot sees dark ground only.
    let dark = |x: f64, y: f64| map.darkness_at(x, y) >= render::INK_SAVER_FROM;
    let mut points = Vec::new();
    for i in 2..(map.width() as i32 - 1) {
        for j in 2..(map.height() as i32 - 1) {
            let (x, y) = (f64::from(i), f64::from(j));
            let clear = (-3..=3)
                .all(|a| (-3..=3).all(|b| dark(x + f64::from(a) * 0.5, y + f64::from(b) * 0.5)));
            if clear {
                points.push((x, y));
            }
        }
    }
    assert!(points.len() > 500, "{} dark points", points.len());
    let darkness = |g: &hpl_playground::map::Ground, (x, y): (f64, f64)| {
        let r = g.reading_at(x, y);
        rule.darkness([r, r])
    };
    let mut worst = 16;
    let mut lost_most = 0;
    let mut readings = std::collections::BTreeMap::new();
    for &p in &points {
        let s = darkness(&seen_solid, p);
        let h = darkness(&seen_hatched, p);
        assert!(
            h >= s - INK_SAVER_LOSS,
            "at {p:?}: hatched {h}/16, solid {s}/16"
        );
        worst = worst.min(h);
        lost_most = lost_most.max(s - h);
        *readings
            .entry(seen_hatched.reading_at(p.0, p.1))
            .or_insert(0usize) += 1;
    }
    let solid_reading = seen_solid.reading_at(points[0].0, points[0].1);
    let solid_dark = darkness(&seen_solid, points[0]);
    // The dark band of the energy rule: well above the grey short cuts (0.45).
    let grey_cut = rule.darkness_of_gray(1.0 - 0.45);
    assert!(
        worst > grey_cut,
        "hatched {worst}/16, grey cut {grey_cut}/16"
    );

    let px_per_cm = 50.0;
    let ink_solid = ink(&hpl_print::raster::render(&solid, px_per_cm).unwrap());
    let ink_hatched = ink(&hpl_print::raster::render(&hatched, px_per_cm).unwrap());
    let saved = 1.0 - ink_hatched / ink_solid;
    println!(
        "justhink, {} dark points: solid reads {solid_reading} ({solid_dark}/16); hatched reads \
         {readings:?} (raw reading: count), at least {worst}/16, at most {lost_most}/16 less; \
         grey cut {grey_cut}/16",
        points.len()
    );
    println!(
        "ink: solid {:.1} %, hatched {:.1} % of the sheet; saved {:.1} % of the ink",
        100.0 * ink_solid,
        100.0 * ink_hatched,
        100.0 * saved
    );
    assert!(saved > 0.1, "saved {:.1} %", 100.0 * saved);
}
