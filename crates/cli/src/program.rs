//! Where the program of `hpl run`, `hpl export-aesl` and `hpl tasks check` comes from: a photo
//! to read, or `--program` text.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use hpl_core::{LayoutMode, Program};

use crate::args::ModelArg;

/// The exit status when a photo has symbols the model is unsure of and they are not accepted.
pub const UNSURE: u8 = 2;

/// `[PHOTO] | --program TEXT`.
#[derive(Args)]
pub struct ProgramArgs {
    /// Photo of the program (or give --program)
    pub photo: Option<PathBuf>,
    /// The program as text, e.g. "up up rotate_left" or "↑ ↑ ↺"
    #[arg(long, value_name = "TEXT", conflicts_with = "photo")]
    pub program: Option<String>,
}

/// How a photo is read into a program.
pub struct PhotoOptions<'a> {
    /// The model.
    pub model: &'a ModelArg,
    /// The photo's layout (`None`: detect it).
    pub mode: Option<LayoutMode>,
    /// Take the program even when some symbols are unsure.
    pub accept_unsure: bool,
    /// Draw what was read on the photo and save it here.
    pub overlay: Option<&'a Path>,
}

impl ProgramArgs {
    /// The program: parsed from `--program`, or read from the photo (saying on stderr what was
    /// read and which symbols to redraw). `None` when the photo has unsure symbols and
    /// `accept_unsure` is off: the command then exits with [`UNSURE`].
    pub fn obtain(&self, photo_options: &PhotoOptions<'_>) -> Result<Option<Program>> {
        match (&self.photo, &self.program) {
            (Some(_), Some(_)) => bail!("give a photo or --program, not both"),
            (None, None) => {
                bail!(
                    "give a photo of the program, or the program as --program \"up up rotate_left\""
                )
            }
            (None, Some(text)) => {
                let program =
                    Program::parse(text).map_err(|e| anyhow::anyhow!("--program: {e}"))?;
                if program.is_empty() {
                    bail!("--program is empty: write the symbols, e.g. \"up up rotate_left\"");
                }
                Ok(Some(program))
            }
            (Some(photo), None) => read_photo(photo, photo_options),
        }
    }
}

fn read_photo(photo: &Path, options: &PhotoOptions<'_>) -> Result<Option<Program>> {
    let reading = options
        .model
        .reader()?
        .read_file(photo, options.mode)
        .map_err(|e| anyhow::anyhow!("{}: {e}", photo.display()))?;
    let program = reading.program();
    note!("{}: {}", photo.display(), program.to_arrows());
    if let Some(out) = options.overlay {
        hpl_reader::overlay::draw(&reading)
            .save(out)
            .with_context(|| format!("could not write overlay {}", out.display()))?;
        note!("{}: what was read, drawn on the photo", out.display());
    }
    let unsure = reading.unsure_positions();
    for &i in &unsure {
        let s = &reading.symbols[i];
        note!(
            "symbol {} looks like {} {} but is only {:.0}% sure: ask the child to redraw it",
            i + 1,
            s.class.arrow(),
            s.class.id(),
            s.confidence * 100.0
        );
    }
    if !unsure.is_empty() && !options.accept_unsure {
        note!(
            "hpl: not running a program with unsure symbols (pass --accept-unsure to run it anyway)"
        );
        return Ok(None);
    }
    Ok(Some(program))
}
