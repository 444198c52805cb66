//! JBike6's bike files, `JBini*.m`: MATLAB assignments that JBike6 runs as a script.
//!
//! The variables are those the JBike6 thesis lists under "Parameters" (units: meters, kilograms and
//! radians; JBike6's frames, see [`crate::bike::jbike6`]), in the order JBike6 writes them:
//!
//! ```text
//! wheelbase = 1.01600000;                                   wheelbase (m)
//! head_angle = 1.23879599;                                  head angle (rad)
//! trail = 0.09096800;                                       trail (m)
//! % rear wheel
//! Drearwheel, mrearwheel, Irearwheel = [Ixx Iyy Izz], alphaIrearwheel
//! % front wheel
//! Dfrontwheel, mfrontwheel, Ifrontwheel = [Ixx Iyy Izz], alphaIfrontwheel
//! % rider
//! mrider, xcmrider, ycmrider, Iriders = [I11 I22 Izz], alphaIriders
//! % frame
//! mframe, xcmframe, ycmframe, Iframes = [I11 I22 Izz], alphaIframes
//! % front fork
//! mfork, ucmfork, vcmfork, Iforks = [I11 I22 Izz], alphaIforks
//! % front basket
//! mbasket, ucmbasket, vcmbasket, Ibaskets = [I11 I22 Izz], alphaIbaskets
//! % rear rack
//! mrack, xcmrack, ycmrack, Itracks = [I11 I22 Izz], alphaTrack
//! ```
//!
//! `D…` is a wheel's diameter, `m…` a mass, `xcm…`/`ycm…` a rear body's centre of mass in x, y and
//! `ucm…`/`vcm…` a front body's in the steer-axis frame u, v (JBike6 saves front bodies in u, v), `I…` the
//! principal moments about the centre of mass and `alphaI…` the angle of axis 1 from +x. A wheel's
//! `Ixx` and `Iyy` must be equal (JBike6's wheels are symmetric) and its `alpha` is then irrelevant; it is
//! read and ignored, and written as 0. The rack's two names are spelt as the thesis prints them
//! (`Itracks`, `alphaTrack`); the regular spellings `Iracks` and `alphaIracks` are read as well.
//!
//! JBike6 writes the gravity g and the critical speeds only as comments (`% g = 9.80665000;`) and does
//! not read them back. whipple writes the same comments and reads `% g = …;` back (or an assignment
//! `g = …;`); without either, g is JBike6's default, 9.80665 m/s². The bike's name is the string
//! `name = '…';` or, failing that, the file name without `JBini` and `.m`, underscores read as spaces;
//! `description = '…';` is its free text. Uncertainties, which JBike6 has no place for, are comments
//! `% uncertainty: mrider = 1.5;` (vector elements as `Iriders(1)`), read back by whipple.
//!
//! The reader understands the MATLAB that such files hold: `%` comments, statements ended by `;` or `,`
//! (several on a line), `...` continuations, strings in quotes, cell arrays of strings, row vectors
//! (`[a b c]`, `[a, b, c]`) and numeric expressions with `pi`, `+ - * / ^` and parentheses (numbers with
//! an `e` or `d` exponent). Other variables are ignored; a line that is none of this is an error naming
//! the file, the line number and the line, as is a number followed by a unit, a variable given twice and
//! a missing variable.
//!
//! Strings follow MATLAB's rules: inside `'…'` a doubled `''` is a quote and `%` is text, so the writer
//! quotes any name or description (newlines become spaces) and the reader gives it back unchanged.
//! Parentheses nest at most 256 deep: deeper is an error, not a stack overflow.

//!
//! The reading and the writing are split by responsibility: `matlab` reads the MATLAB (tokens,
//! statements, values), `vars` maps JBike6's variables to the slots of the JBike6 description and
//! back, `read` turns a file into a [`crate::bike::Bike`] ([`crate::bike::Bike::from_jbini_str`]) and
//! `write` writes one ([`crate::bike::Bike::to_jbini_string`]).

mod matlab;
mod read;
mod vars;
mod write;

pub(crate) use vars::is_jbini_name;

/// JBike6's default gravity (m/s²), used when a JBini file gives none.
pub const DEFAULT_G: f64 = 9.80665;

/// How many digits a JBini file is written with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// Shortest round-trip decimals (up to 17 significant digits): reading the file back gives
    /// bit-identical parameters.
    #[default]
    Full,
    /// Eight decimals, as JBike6 writes its files (`wheelbase = 1.01600000;`).
    Jbike6,
}
