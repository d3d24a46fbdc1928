//! The energy rule: driving costs energy, more on darker ground, and the LEDs show what is left.
//!
//! This is the one definition that the robot executes (the step program in `hpl-step-program`
//! computes exactly this, tick by tick, in the Aseba VM's 16-bit integers) and that the
//! simulator uses. It is written in integer arithmetic for that reason, and every intermediate
//! value is bounded so that it fits an `i16` on the robot ([`EnergyRule::validate`]).
//!
//! Per tick of the 100 Hz `motor` event:
//! 1. the ground's darkness `d` in sixteenths, from the mean of the two ground sensors `g`:
//!    `d = clamp((white − g) · 16 / (white − black), 0, 16)` (C division, towards zero);
//! 2. the wheel travel `w = (|left| + |right|) / 16` from the motor targets, so turning on the
//!    spot costs as much as driving;
//! 3. `cost = w · (16 + dark_extra · d)`: on white ground 16 per unit of travel, on black
//!    `16 · (1 + dark_extra)`;
//! 4. the cost is added to a carry, and every [`EnergyRule::cost_per_energy`] of carry takes one
//!    unit of energy. At zero energy the robot stops.
//!
//! With the defaults (capacity 16 000, black four times dearer than white) an 11 cm step at
//! cruise speed uses about 1 030 units on white and about 4 100 on black: a child can drive about
//! 15 steps on white ground, or 4 across black.
//!
//! The LEDs: the eight circle LEDs show the energy left in eighths (an LED is lit while its
//! eighth is not used up, so the last one goes out at zero), the top LED is green above half,
//! yellow above a fifth, red below.

use crate::ground::GroundResponse;
use crate::profile::RobotProfile;
use serde::{Deserialize, Serialize};

/// The sensor reading and cost constants of the energy rule.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct EnergyRule {
    /// Energy at the start of a program.
    pub capacity: i16,
    /// Ground sensor reading on white paper (the playground reads about 938).
    pub white: i16,
    /// Ground sensor reading on black (the playground reads about 77).
    pub black: i16,
    /// How many times dearer black ground is than white, minus one.
    pub dark_extra: i16,
    /// Cost units per unit of energy.
    pub cost_per_energy: i16,
}

impl Default for EnergyRule {
    fn default() -> Self {
        EnergyRule {
            capacity: 16_000,
            white: 938,
            black: 77,
            dark_extra: 3,
            cost_per_energy: 64,
        }
    }
}

/// The colour of the top LED (each channel 0..=32, the Thymio's range).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TopColour {
    /// More than half left.
    Green,
    /// More than a fifth left.
    Yellow,
    /// A fifth or less.
    Red,
}

impl TopColour {
    /// The `leds.top(r, g, b)` arguments.
    pub fn rgb(self) -> [i16; 3] {
        match self {
            TopColour::Green => [0, 32, 0],
            TopColour::Yellow => [32, 32, 0],
            TopColour::Red => [32, 0, 0],
        }
    }
}

/// The largest motor target magnitude the rule accepts (the Thymio's limit).
const MAX_SPEED: i32 = 500;

impl EnergyRule {
    /// The rule for the robot of `profile`: the default constants, with `white` and `black`
    /// from its ground response, so that the robot's darkness runs from its own white paper to
    /// its own black. The default profile gives the default rule.
    pub fn for_profile(profile: &RobotProfile) -> EnergyRule {
        profile.energy_rule()
    }

    /// This rule with `white` and `black` the readings of `ground` on grey 1 and grey 0,
    /// rounded; every other constant is kept.
    pub fn with_ground(self, ground: &GroundResponse) -> EnergyRule {
        EnergyRule {
            white: ground.reading_i16(1.0),
            black: ground.reading_i16(0.0),
            ..self
        }
    }

    /// Checks that every intermediate value fits the robot's 16-bit arithmetic.
    ///
    /// # Errors
    /// A sentence saying which constant is out of range.
    pub fn validate(&self) -> Result<(), String> {
        if self.capacity < 8 {
            return Err(format!(
                "capacity must be at least 8, not {}",
                self.capacity
            ));
        }
        if !(0..=1023).contains(&self.black) || !(0..=1023).contains(&self.white) {
            return Err("ground readings must lie within 0..=1023".into());
        }
        if self.white - self.black < 16 {
            return Err(format!(
                "white ({}) must read at least 16 more than black ({})",
                self.white, self.black
            ));
        }
        if !(0..=30).contains(&self.dark_extra) {
            return Err(format!(
                "dark_extra must lie within 0..=30, not {}",
                self.dark_extra
            ));
        }
        if !(1..=1024).contains(&self.cost_per_energy) {
            return Err(format!(
                "cost_per_energy must lie within 1..=1024, not {}",
                self.cost_per_energy
            ));
        }
        // The largest cost of one tick, plus the carry, must fit an i16.
        let max_cost = self.max_cost_per_tick();
        if max_cost + i32::from(self.cost_per_energy) > i32::from(i16::MAX) {
            return Err("dark_extra is too large for 16-bit arithmetic".into());
        }
        if i32::from(self.capacity) + self.capacity_eighth() > i32::from(i16::MAX) {
            return Err("capacity is too large for 16-bit arithmetic".into());
        }
        Ok(())
    }

    fn max_cost_per_tick(&self) -> i32 {
        (2 * MAX_SPEED / 16) * (16 + 16 * i32::from(self.dark_extra))
    }

    /// `white − black`.
    #[inline]
    pub fn range(&self) -> i32 {
        i32::from(self.white) - i32::from(self.black)
    }

    /// The darkness under the robot in sixteenths (0 white … 16 black), from both ground sensors.
    #[inline]
    pub fn darkness(&self, ground: [i16; 2]) -> i32 {
        let g = (i32::from(ground[0]) + i32::from(ground[1])) / 2;
        ((i32::from(self.white) - g) * 16 / self.range()).clamp(0, 16)
    }

    /// The darkness in sixteenths for a ground of grey level `gray` (0 black … 1 white), as the
    /// Thymio's ground sensor would read it: the playground's model
    /// `884 · sigmoid(9 · (gray − 0.44)) + 60`, without its noise.
    pub fn darkness_of_gray(&self, gray: f64) -> i32 {
        let reading = ground_reading(gray).round() as i16;
        self.darkness([reading, reading])
    }

    /// The cost of one tick at these motor targets and ground readings (inlined: the simulator
    /// and the planner call it for every tick they drive).
    #[inline]
    pub fn tick_cost(&self, left: i16, right: i16, ground: [i16; 2]) -> i32 {
        let travel =
            (i32::from(left).abs().min(MAX_SPEED) + i32::from(right).abs().min(MAX_SPEED)) / 16;
        travel * (16 + i32::from(self.dark_extra) * self.darkness(ground))
    }

    /// An eighth of the capacity, rounded up (at least 1).
    pub fn capacity_eighth(&self) -> i32 {
        ((i32::from(self.capacity) + 7) / 8).max(1)
    }

    /// How many of the eight circle LEDs are lit with `energy` left.
    pub fn circle_lit(&self, energy: i32) -> i32 {
        let eighth = self.capacity_eighth();
        ((energy.max(0) + eighth - 1) / eighth).min(8)
    }

    /// The arguments of `leds.circle`: 32 for a lit LED, 0 for a dark one.
    pub fn circle_leds(&self, energy: i32) -> [i16; 8] {
        let lit = self.circle_lit(energy);
        std::array::from_fn(|i| if (i as i32) < lit { 32 } else { 0 })
    }

    /// Energy above which the top LED is green.
    pub fn green_above(&self) -> i32 {
        i32::from(self.capacity) / 2
    }

    /// Energy above which the top LED is yellow (and at or below which it is red).
    pub fn yellow_above(&self) -> i32 {
        i32::from(self.capacity) / 5
    }

    /// The top LED's colour with `energy` left.
    pub fn top_colour(&self, energy: i32) -> TopColour {
        if energy > self.green_above() {
            TopColour::Green
        } else if energy > self.yellow_above() {
            TopColour::Yellow
        } else {
            TopColour::Red
        }
    }
}

/// The playground's ground-sensor model (Enki `GroundSensor(…, 0.44, 9, 884, 60, …)`): the
/// reading for a ground of grey level `gray` in 0..=1, without noise.
pub fn ground_reading(gray: f64) -> f64 {
    884.0 / (1.0 + (-9.0 * (gray.clamp(0.0, 1.0) - 0.44)).exp()) + 60.0
}

/// Energy bookkeeping, tick by tick, exactly as the robot does it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EnergyMeter {
    rule: EnergyRule,
    energy: i32,
    carry: i32,
}

impl EnergyMeter {
    /// A full meter.
    pub fn new(rule: EnergyRule) -> EnergyMeter {
        let energy = i32::from(rule.capacity);
        EnergyMeter {
            rule,
            energy,
            carry: 0,
        }
    }

    /// Energy left.
    pub fn energy(&self) -> i32 {
        self.energy
    }

    /// Energy used so far.
    pub fn used(&self) -> i32 {
        i32::from(self.rule.capacity) - self.energy
    }

    /// The rule.
    pub fn rule(&self) -> &EnergyRule {
        &self.rule
    }

    /// Whether the energy is used up.
    pub fn is_empty(&self) -> bool {
        self.energy <= 0
    }

    /// Accounts for one tick; returns the energy taken.
    pub fn tick(&mut self, left: i16, right: i16, ground: [i16; 2]) -> i32 {
        self.carry += self.rule.tick_cost(left, right, ground);
        let taken = self.carry / i32::from(self.rule.cost_per_energy);
        self.carry %= i32::from(self.rule.cost_per_energy);
        self.energy = (self.energy - taken).max(0);
        taken
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_rule_fits_sixteen_bits() {
        EnergyRule::default().validate().unwrap();
        let too_dark = EnergyRule {
            dark_extra: 40,
            ..EnergyRule::default()
        };
        assert!(too_dark.validate().is_err());
        let flat = EnergyRule {
            white: 100,
            black: 95,
            ..EnergyRule::default()
        };
        assert!(flat.validate().unwrap_err().contains("white"));
    }

    #[test]
    fn the_default_profile_gives_the_default_rule() {
        assert_eq!(RobotProfile::default().energy_rule(), EnergyRule::default());
        assert_eq!(
            EnergyRule::for_profile(&RobotProfile::default()),
            EnergyRule::default()
        );
        let faded = GroundResponse {
            patches: vec![(0.0, 195.4), (0.5, 755.0), (1.0, 932.3)],
        };
        let rule = EnergyRule {
            capacity: 9000,
            ..EnergyRule::default()
        }
        .with_ground(&faded);
        assert_eq!((rule.white, rule.black, rule.capacity), (932, 195, 9000));
        rule.validate().unwrap();
    }

    #[test]
    fn darkness_spans_white_to_black() {
        let r = EnergyRule::default();
        assert_eq!(r.darkness([938, 938]), 0);
        assert_eq!(r.darkness([1000, 990]), 0);
        assert_eq!(r.darkness([77, 77]), 16);
        assert_eq!(r.darkness([0, 10]), 16);
        assert_eq!(r.darkness([508, 508]), 7); // (938-508)*16/861 = 7.99 → 7
        assert_eq!(r.darkness_of_gray(1.0), 0);
        assert_eq!(r.darkness_of_gray(0.0), 16);
        let mid = r.darkness_of_gray(0.44);
        assert!((7..=9).contains(&mid), "{mid}");
    }

    #[test]
    fn black_ground_costs_four_times_white() {
        let r = EnergyRule::default();
        let white = r.tick_cost(200, 200, [938, 938]);
        let black = r.tick_cost(200, 200, [77, 77]);
        assert_eq!(white, 25 * 16);
        assert_eq!(black, 4 * white);
        // Spinning costs like driving; standing still costs nothing.
        assert_eq!(r.tick_cost(-200, 200, [938, 938]), white);
        assert_eq!(r.tick_cost(0, 0, [77, 77]), 0);
    }

    #[test]
    fn the_meter_carries_fractions_and_stops_at_zero() {
        let mut m = EnergyMeter::new(EnergyRule::default());
        // 400 cost per tick = 6.25 energy: 6, 6, 6, 7, ...
        let taken: Vec<i32> = (0..4).map(|_| m.tick(200, 200, [938, 938])).collect();
        assert_eq!(taken, [6, 6, 6, 7]);
        assert_eq!(m.used(), 25);
        // An 11 cm step (165 ticks at 201) on white, then on black.
        let mut m = EnergyMeter::new(EnergyRule::default());
        for _ in 0..165 {
            m.tick(201, 201, [938, 938]);
        }
        assert!((1000..1060).contains(&m.used()), "{}", m.used());
        while !m.is_empty() {
            m.tick(500, 500, [77, 77]);
        }
        assert_eq!(m.energy(), 0);
    }

    #[test]
    fn leds_show_what_is_left() {
        let r = EnergyRule::default();
        assert_eq!(r.circle_leds(16_000), [32; 8]);
        assert_eq!(r.circle_lit(15_999), 8);
        assert_eq!(r.circle_lit(14_000), 7);
        assert_eq!(r.circle_lit(1), 1);
        assert_eq!(r.circle_lit(0), 0);
        assert_eq!(r.circle_leds(2001), [32, 32, 0, 0, 0, 0, 0, 0]);
        assert_eq!(r.top_colour(16_000), TopColour::Green);
        assert_eq!(r.top_colour(8_000), TopColour::Yellow);
        assert_eq!(r.top_colour(3_201), TopColour::Yellow);
        assert_eq!(r.top_colour(3_200), TopColour::Red);
        assert_eq!(r.top_colour(0).rgb(), [32, 0, 0]);
    }
}
