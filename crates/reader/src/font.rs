//! The picture font for the plots: hpl-print's, the one font embedded in the workspace.

pub(crate) use hpl_print::font;
