//! Prints the step-table segment of every symbol on the default profile, with its error.
use hpl_core::{RobotProfile, Symbol, motion};

fn main() {
    let p = RobotProfile::default();
    for s in Symbol::ALL {
        let seg = motion::segment_for(s, &p);
        let got = motion::advance(motion::Pose::default(), seg, &p);
        let want = motion::ideal_motion(motion::Pose::default(), s, &p);
        println!(
            "{:<14} {:?}  error {:.4} cm {:.4}°",
            s.id(),
            seg,
            got.distance(&want),
            got.heading_error_deg(&want)
        );
    }
}
