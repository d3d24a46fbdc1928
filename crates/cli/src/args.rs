//! The arguments several commands share, each defined once and `#[command(flatten)]`ed into
//! the commands that take it.
//!
//! Where one command words an argument's help differently (its `--model` has another use, say),
//! the command replaces the sentence with `#[command(mut_arg("model", help("…")))]`.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Arg, Args, ValueEnum};
use hpl_core::{LayoutMode, RobotProfile};
use hpl_reader::{Model, Reader};
use hpl_words::Language;

/// Replaces the help sentence of a shared argument in one command (see the module docs).
pub fn help(text: &'static str) -> impl FnOnce(Arg) -> Arg {
    move |arg| arg.help(text)
}

/// `--model M`: the model that reads photos.
#[derive(Args)]
pub struct ModelArg {
    /// Model file (default: the shipped model)
    #[arg(long, value_name = "M")]
    pub model: Option<PathBuf>,
}

impl ModelArg {
    /// The model from `--model`, or the shipped one.
    pub fn load(&self) -> Result<Model> {
        Ok(Model::load_or_shipped(self.model.as_deref())?)
    }

    /// A reader with the model from `--model`, or the shipped one.
    pub fn reader(&self) -> Result<Reader> {
        Ok(Reader::new(self.load()?))
    }
}

/// The values of `--mode`: how the arrows are laid out on a photo.
#[derive(Clone, Copy, ValueEnum)]
pub enum Mode {
    // No doc comments on the values: clap would list them in the help as a table.
    Auto,
    Sheet,
    Cards,
}

impl Mode {
    /// The layout, or `None` to detect it.
    pub fn layout(self) -> Option<LayoutMode> {
        match self {
            Mode::Auto => None,
            Mode::Sheet => Some(LayoutMode::Sheet),
            Mode::Cards => Some(LayoutMode::Cards),
        }
    }
}

/// `--mode auto|sheet|cards`: the layout of the photos to read.
#[derive(Args)]
pub struct ModeArg {
    /// Layout of the photo
    #[arg(long, value_enum, default_value = "auto")]
    pub mode: Mode,
}

impl ModeArg {
    /// The layout, or `None` to detect it.
    pub fn layout(&self) -> Option<LayoutMode> {
        self.mode.layout()
    }
}

/// `--lang LANG`: the language of what children and teachers read.
#[derive(Args)]
pub struct LangArg {
    /// Language of the feedback and task texts: en, fr, de or it (default: from LC_ALL,
    /// LC_MESSAGES or LANG, else English)
    #[arg(long, value_name = "LANG")]
    pub lang: Option<Language>,
}

impl LangArg {
    /// The language asked for, else the environment's, else English.
    pub fn language(&self) -> Language {
        self.lang
            .or_else(Language::from_env)
            .unwrap_or(Language::En)
    }
}

/// `--profile FILE`: a robot's speeds and turn rates.
#[derive(Args)]
pub struct ProfileArg {
    /// Robot profile (JSON, as written by `hpl calibrate`)
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
}

impl ProfileArg {
    /// The profile file, or the default (the simulator's) profile; checked.
    pub fn load(&self) -> Result<RobotProfile> {
        let profile = match &self.profile {
            None => RobotProfile::default(),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("cannot read the profile {}", p.display()))?;
                serde_json::from_str(&text)
                    .with_context(|| format!("{} is not a robot profile (JSON)", p.display()))?
            }
        };
        profile
            .validate()
            .map_err(|e| anyhow::anyhow!("robot profile: {e}"))?;
        Ok(profile)
    }
}

/// `--robot ADDR` where it may be left out (`hpl run` predicts the run instead, `hpl calibrate`
/// only prints the strip), and `--node N` for one robot behind an address that leads to
/// several.
#[derive(Args)]
pub struct RobotArg {
    /// The robot: tcp:HOST:PORT or serial:PATH, with #N for one node behind it, or a robot's
    /// name in the robots file
    #[arg(long, value_name = "ADDR")]
    pub robot: Option<String>,
    /// The node behind --robot's address, when it leads to several robots
    #[arg(long, value_name = "N", requires = "robot")]
    pub node: Option<u16>,
}

/// `--timeout S`: how long to wait for a robot's answers.
#[derive(Args)]
pub struct TimeoutArg {
    /// Seconds to wait for the robot's answers
    #[arg(long, default_value_t = 5.0, value_name = "S")]
    pub timeout: f64,
}

impl TimeoutArg {
    /// The timeout, checked: more than 0 and at most an hour.
    pub fn duration(&self) -> Result<Duration> {
        let seconds = self.timeout;
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
            bail!("--timeout must be a number of seconds in (0, 3600], not {seconds}");
        }
        Ok(Duration::from_secs_f64(seconds))
    }
}
