//! `hpl`: read photos of hand-drawn arrows into robot programs, and make, train and measure the
//! models that do it.
//!
//! This file only parses the command line and hands it to the command's arguments: each command
//! is one `#[derive(Args)]` struct whose `run()` calls the libraries and presents what they
//! return (see the modules).

// The doc comments of the commands are clap's help text, where `<id>` is meant literally.
#![allow(rustdoc::invalid_html_tags)]

#[macro_use]
mod output;

mod args;
mod lab;
mod playground;
mod print;
mod program;
mod read;
mod robot;
mod robots;
mod serve;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "hpl",
    version,
    about = "HPL: handwritten arrow programs for the Thymio II robot"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The commands, in the order `hpl --help` lists them.
#[derive(Subcommand)]
enum Command {
    Read(read::ReadArgs),
    Classify(read::ClassifyArgs),
    Synth(lab::SynthArgs),
    Train(lab::TrainArgs),
    Collect(lab::CollectArgs),
    Eval(lab::EvalArgs),
    Robot(robot::RobotArgs),
    Run(robot::RunArgs),
    Sim(playground::SimArgs),
    Plan(playground::PlanArgs),
    Tasks(playground::TasksArgs),
    Map(playground::MapArgs),
    Print(print::PrintArgs),
    ExportAesl(robot::ExportAeslArgs),
    Calibrate(robot::CalibrateArgs),
    Stop(robot::StopArgs),
    Compare(lab::CompareArgs),
    Serve(serve::ServeArgs),
    ExportGlyphs(serve::ExportGlyphsArgs),
}

impl Command {
    fn run(self) -> anyhow::Result<ExitCode> {
        match self {
            Command::Read(args) => args.run(),
            Command::Classify(args) => args.run(),
            Command::Synth(args) => args.run(),
            Command::Train(args) => args.run(),
            Command::Collect(args) => args.run(),
            Command::Eval(args) => args.run(),
            Command::Robot(args) => args.run(),
            Command::Run(args) => args.run(),
            Command::Sim(args) => args.run(),
            Command::Plan(args) => args.run(),
            Command::Tasks(args) => args.run(),
            Command::Map(args) => args.run(),
            Command::Print(args) => args.run(),
            Command::ExportAesl(args) => args.run(),
            Command::Calibrate(args) => args.run(),
            Command::Stop(args) => args.run(),
            Command::Compare(args) => args.run(),
            Command::Serve(args) => args.run(),
            Command::ExportGlyphs(args) => args.run(),
        }
    }
}

fn main() -> ExitCode {
    Cli::parse()
        .command
        .run()
        .unwrap_or_else(|e| output::failure(&e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_well_formed() {
        Cli::command().debug_assert();
    }
}
