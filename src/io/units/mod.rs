//! Unit-aware quantities in configs.
//!
//! A run declares a [`UnitSystem`]. A dimensional value is either a bare number, meaning the
//! system's unit for that [`Kind`] (e.g. g/(cm s) for a viscosity in cgs), or a string
//! `"<number> <unit>"` such as `"10 cP"`, `"40 mmHg"` or `"1e-3 Pa s"`. [`parse_quantity`]
//! checks the unit's dimension against the kind the key expects and converts the value into
//! the run's system.
//!
//! Unit grammar (whitespace around operators is optional):
//!
//! ```text
//! quantity := number [unit]
//! unit     := factor { ("*" | " " | "/") factor }   evaluated left to right
//! factor   := atom [ "^" ["+"|"-"] integer | "^(" ["-"] integer ")" ]
//! atom     := symbol | "1" | "(" unit ")"
//! symbol   := [prefix] base | named
//! prefix   := n | u | µ | m | c | k | M          (1e-9 .. 1e6)
//! base     := m | s | g | Pa | L | l | P | N | J | Hz
//! named    := mmHg | cmH2O | dyn | min | h | cc
//! ```
//!
//! A product after a `/` (`g/cm s`, `g/cm*s`) is rejected as ambiguous: write `g/(cm s)`.

use std::fmt;

/// Exponents of length, mass and time of a physical dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Dim {
    pub l: i32,
    pub m: i32,
    pub t: i32,
}

impl Dim {
    pub const NONE: Dim = Dim::new(0, 0, 0);

    /// The dimension `L^l M^m T^t`.
    pub const fn new(l: i32, m: i32, t: i32) -> Self {
        Dim { l, m, t }
    }
    fn mul(self, o: Dim) -> Dim {
        Dim::new(self.l + o.l, self.m + o.m, self.t + o.t)
    }
    fn pow(self, n: i32) -> Dim {
        Dim::new(self.l * n, self.m * n, self.t * n)
    }
}

impl fmt::Display for Dim {
    /// `M L^-1 T^-2` style (mass, length, time); `1` for a dimensionless quantity.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        for (sym, e) in [("M", self.m), ("L", self.l), ("T", self.t)] {
            match e {
                0 => {}
                1 => parts.push(sym.to_string()),
                _ => parts.push(format!("{sym}^{e}")),
            }
        }
        if parts.is_empty() {
            write!(f, "1")
        } else {
            write!(f, "{}", parts.join(" "))
        }
    }
}

/// The unit system a run's bare numbers are expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnitSystem {
    /// m, kg, s.
    Si,
    /// cm, g, s.
    Cgs,
    /// mm, g, s (pressure in Pa, viscosity in Pa s).
    MmGS,
    /// No units: every value is a bare number; unit suffixes are errors.
    Nondimensional,
}

impl UnitSystem {
    pub const ALL: [UnitSystem; 4] = [
        UnitSystem::Si,
        UnitSystem::Cgs,
        UnitSystem::MmGS,
        UnitSystem::Nondimensional,
    ];

    /// The name used in configs: `si`, `cgs`, `mm-g-s`, `nondimensional`.
    pub fn name(self) -> &'static str {
        match self {
            UnitSystem::Si => "si",
            UnitSystem::Cgs => "cgs",
            UnitSystem::MmGS => "mm-g-s",
            UnitSystem::Nondimensional => "nondimensional",
        }
    }
    /// Parses a config name (see [`UnitSystem::name`]).
    pub fn from_name(s: &str) -> Option<Self> {
        UnitSystem::ALL.into_iter().find(|u| u.name() == s)
    }
    /// Size of the system's length, mass and time units in m, kg, s (`None` when
    /// nondimensional).
    pub fn base_si(self) -> Option<[f64; 3]> {
        match self {
            UnitSystem::Si => Some([1.0, 1.0, 1.0]),
            UnitSystem::Cgs => Some([1e-2, 1e-3, 1.0]),
            UnitSystem::MmGS => Some([1e-3, 1e-3, 1.0]),
            UnitSystem::Nondimensional => None,
        }
    }
    /// Size in SI of the system's unit of dimension `d` (1 when nondimensional).
    pub fn unit_in_si(self, d: Dim) -> f64 {
        match self.base_si() {
            Some([l, m, t]) => l.powi(d.l) * m.powi(d.m) * t.powi(d.t),
            None => 1.0,
        }
    }
}

impl fmt::Display for UnitSystem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a config key measures; fixes the dimension a unit must have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    Length,
    Time,
    Mass,
    Velocity,
    Density,
    /// Dynamic viscosity mu.
    Viscosity,
    /// Kinematic viscosity nu = mu / rho.
    KinematicViscosity,
    /// Pressure, stress or elastic modulus.
    Pressure,
    Volume,
    Frequency,
    /// Force per length: a spring or tether stiffness (`kappa` of a target point).
    Stiffness,
    /// Force per velocity: a damping coefficient (`eta` of a target point).
    Damping,
    Dimensionless,
}

impl Kind {
    pub fn dim(self) -> Dim {
        match self {
            Kind::Length => Dim::new(1, 0, 0),
            Kind::Time => Dim::new(0, 0, 1),
            Kind::Mass => Dim::new(0, 1, 0),
            Kind::Velocity => Dim::new(1, 0, -1),
            Kind::Density => Dim::new(-3, 1, 0),
            Kind::Viscosity => Dim::new(-1, 1, -1),
            Kind::KinematicViscosity => Dim::new(2, 0, -1),
            Kind::Pressure => Dim::new(-1, 1, -2),
            Kind::Volume => Dim::new(3, 0, 0),
            Kind::Frequency => Dim::new(0, 0, -1),
            Kind::Stiffness => Dim::new(0, 1, -2),
            Kind::Damping => Dim::new(0, 1, -1),
            Kind::Dimensionless => Dim::NONE,
        }
    }
    /// Noun with article, as used in messages: "a dynamic viscosity".
    pub fn noun(self) -> &'static str {
        match self {
            Kind::Length => "a length",
            Kind::Time => "a time",
            Kind::Mass => "a mass",
            Kind::Velocity => "a velocity",
            Kind::Density => "a density",
            Kind::Viscosity => "a dynamic viscosity",
            Kind::KinematicViscosity => "a kinematic viscosity",
            Kind::Pressure => "a pressure",
            Kind::Volume => "a volume",
            Kind::Frequency => "a frequency",
            Kind::Stiffness => "a stiffness (force per length)",
            Kind::Damping => "a damping coefficient (force per velocity)",
            Kind::Dimensionless => "a dimensionless number",
        }
    }
    /// The unit a bare number of this kind is in, written so that [`parse_quantity`] reads it
    /// back (`""` for dimensionless kinds and in the nondimensional system).
    pub fn default_unit(self, sys: UnitSystem) -> &'static str {
        use Kind::*;
        use UnitSystem::*;
        match (sys, self) {
            (Nondimensional, _) | (_, Dimensionless) => "",
            (_, Time) => "s",
            (_, Frequency) => "1/s",
            (Si, Length) => "m",
            (Si, Mass) => "kg",
            (Si, Velocity) => "m/s",
            (Si, Density) => "kg/m^3",
            (Si, Viscosity) => "Pa s",
            (Si, KinematicViscosity) => "m^2/s",
            (Si, Pressure) => "Pa",
            (Si, Volume) => "m^3",
            (Si, Stiffness) => "N/m",
            (Si, Damping) => "N s/m",
            (Cgs, Length) => "cm",
            (Cgs, Mass) => "g",
            (Cgs, Velocity) => "cm/s",
            (Cgs, Density) => "g/cm^3",
            (Cgs, Viscosity) => "g/(cm s)",
            (Cgs, KinematicViscosity) => "cm^2/s",
            (Cgs, Pressure) => "dyn/cm^2",
            (Cgs, Volume) => "cm^3",
            (Cgs, Stiffness) => "dyn/cm",
            (Cgs, Damping) => "dyn s/cm",
            (MmGS, Length) => "mm",
            (MmGS, Mass) => "g",
            (MmGS, Velocity) => "mm/s",
            (MmGS, Density) => "g/mm^3",
            (MmGS, Viscosity) => "Pa s",
            (MmGS, KinematicViscosity) => "mm^2/s",
            (MmGS, Pressure) => "Pa",
            (MmGS, Volume) => "mm^3",
            (MmGS, Stiffness) => "g/s^2",
            (MmGS, Damping) => "g/s",
        }
    }
    /// "a dynamic viscosity, default unit g/(cm s) in cgs" (or "..., nondimensional").
    pub fn describe(self, sys: UnitSystem) -> String {
        match (sys, self.default_unit(sys)) {
            (UnitSystem::Nondimensional, _) => format!("{}, nondimensional", self.noun()),
            (_, "") => self.noun().to_string(),
            (_, u) => format!("{}, default unit {u} in {sys}", self.noun()),
        }
    }
}

/// Why a quantity did not parse or has the wrong dimension. Messages quote the text given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitError {
    #[error(
        "'{text}' does not start with a number (expected \"<number> <unit>\", e.g. \"0.2 mm\")"
    )]
    NoNumber { text: String },
    #[error("'{text}' is not a finite number")]
    NotFinite { text: String },
    #[error("cannot read unit '{unit}': {why}")]
    Syntax { unit: String, why: String },
    #[error("unknown unit '{symbol}' in '{unit}'")]
    UnknownUnit { unit: String, symbol: String },
    #[error("expected {} ({}), got '{unit}' ({got})", .expected.noun(), .expected.dim())]
    WrongDimension {
        expected: Kind,
        unit: String,
        got: Dim,
    },
    #[error("the run is nondimensional: give a bare number, not '{text}'")]
    UnitInNondimensional { text: String },
}

/// A parsed unit expression: its size in SI and its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub si: f64,
    pub dim: Dim,
}

impl Unit {
    const ONE: Unit = Unit {
        si: 1.0,
        dim: Dim::NONE,
    };

    fn mul(self, o: Unit) -> Unit {
        Unit {
            si: self.si * o.si,
            dim: self.dim.mul(o.dim),
        }
    }
    fn pow(self, n: i32) -> Unit {
        Unit {
            si: self.si.powi(n),
            dim: self.dim.pow(n),
        }
    }
}

/// Conventional millimetre of mercury, Pa (13595.1 kg/m^3 x 9.80665 m/s^2 x 1 mm).
pub const MMHG_PA: f64 = 133.322387415;
/// Conventional centimetre of water, Pa.
pub const CMH2O_PA: f64 = 98.0665;

const PREFIXES: [(&str, f64); 8] = [
    ("n", 1e-9),
    ("u", 1e-6),
    ("µ", 1e-6),
    ("μ", 1e-6),
    ("m", 1e-3),
    ("c", 1e-2),
    ("k", 1e3),
    ("M", 1e6),
];

/// Symbols that take a prefix.
fn base_unit(s: &str) -> Option<Unit> {
    let u = |si, l, m, t| {
        Some(Unit {
            si,
            dim: Dim::new(l, m, t),
        })
    };
    match s {
        "m" => u(1.0, 1, 0, 0),
        "s" => u(1.0, 0, 0, 1),
        "g" => u(1e-3, 0, 1, 0),
        "Pa" => u(1.0, -1, 1, -2),
        "L" | "l" => u(1e-3, 3, 0, 0),
        "P" => u(0.1, -1, 1, -1),
        "N" => u(1.0, 1, 1, -2),
        "J" => u(1.0, 2, 1, -2),
        "Hz" => u(1.0, 0, 0, -1),
        _ => None,
    }
}

/// Symbols that take no prefix (matched before prefix splitting, so `min` is minutes).
fn named_unit(s: &str) -> Option<Unit> {
    let u = |si, l, m, t| {
        Some(Unit {
            si,
            dim: Dim::new(l, m, t),
        })
    };
    match s {
        "mmHg" => u(MMHG_PA, -1, 1, -2),
        "cmH2O" => u(CMH2O_PA, -1, 1, -2),
        "dyn" => u(1e-5, 1, 1, -2),
        "min" => u(60.0, 0, 0, 1),
        "h" => u(3600.0, 0, 0, 1),
        "cc" => u(1e-6, 3, 0, 0),
        _ => None,
    }
}

fn symbol(s: &str) -> Option<Unit> {
    if let Some(u) = named_unit(s).or_else(|| base_unit(s)) {
        return Some(u);
    }
    PREFIXES.iter().find_map(|(p, f)| {
        let rest = s.strip_prefix(p)?;
        base_unit(rest).map(|u| Unit {
            si: u.si * f,
            dim: u.dim,
        })
    })
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Sym(String),
    Int(i32),
    Star,
    Slash,
    Caret,
    Minus,
    Plus,
    LParen,
    RParen,
    /// Whitespace between two operands: implicit multiplication.
    Space,
}

fn is_sym_char(c: char) -> bool {
    c.is_alphabetic() || c == 'µ' || c == 'μ'
}

fn tokenize(unit: &str) -> Result<Vec<Tok>, UnitError> {
    let syntax = |why: String| UnitError::Syntax {
        unit: unit.to_string(),
        why,
    };
    let mut out = Vec::new();
    let chars: Vec<char> = unit.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            while i < chars.len() && chars[i].is_whitespace() {
                i += 1;
            }
            out.push(Tok::Space);
            continue;
        }
        if is_sym_char(c) {
            let start = i;
            // Digits may follow letters inside a symbol (cmH2O).
            while i < chars.len() && (is_sym_char(chars[i]) || chars[i].is_ascii_digit()) {
                i += 1;
            }
            out.push(Tok::Sym(chars[start..i].iter().collect()));
            continue;
        }
        if c.is_ascii_digit() {
            let start = i;
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
            let s: String = chars[start..i].iter().collect();
            let n = s
                .parse()
                .map_err(|_| syntax(format!("integer '{s}' too large")))?;
            out.push(Tok::Int(n));
            continue;
        }
        out.push(match c {
            '*' | '·' => Tok::Star,
            '/' => Tok::Slash,
            '^' => Tok::Caret,
            '-' => Tok::Minus,
            '+' => Tok::Plus,
            '(' => Tok::LParen,
            ')' => Tok::RParen,
            _ => return Err(syntax(format!("unexpected character '{c}'"))),
        });
        i += 1;
    }
    // Whitespace only means multiplication between two operands; drop it elsewhere.
    let mut cleaned: Vec<Tok> = Vec::with_capacity(out.len());
    for (k, t) in out.iter().enumerate() {
        if *t == Tok::Space {
            let prev_operand = matches!(
                cleaned.last(),
                Some(Tok::Sym(_) | Tok::Int(_) | Tok::RParen)
            );
            let next_operand = matches!(out.get(k + 1), Some(Tok::Sym(_) | Tok::LParen));
            if prev_operand && next_operand {
                cleaned.push(Tok::Space);
            }
        } else {
            cleaned.push(t.clone());
        }
    }
    Ok(cleaned)
}

struct Parser<'a> {
    unit: &'a str,
    toks: Vec<Tok>,
    pos: usize,
}

impl Parser<'_> {
    fn err(&self, why: impl Into<String>) -> UnitError {
        UnitError::Syntax {
            unit: self.unit.to_string(),
            why: why.into(),
        }
    }
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }
    fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).cloned();
        self.pos += 1;
        t
    }
    fn expr(&mut self) -> Result<Unit, UnitError> {
        let mut acc = self.factor()?;
        let mut after_slash = false;
        loop {
            match self.peek() {
                Some(Tok::Star | Tok::Space) => {
                    if after_slash {
                        return Err(self.err(
                            "a product after '/' is ambiguous; put the denominator in \
                             parentheses, e.g. g/(cm s)",
                        ));
                    }
                    self.pos += 1;
                    acc = acc.mul(self.factor()?);
                }
                Some(Tok::Slash) => {
                    self.pos += 1;
                    acc = acc.mul(self.factor()?.pow(-1));
                    after_slash = true;
                }
                _ => return Ok(acc),
            }
        }
    }
    fn factor(&mut self) -> Result<Unit, UnitError> {
        let base = self.atom()?;
        if self.peek() != Some(&Tok::Caret) {
            return Ok(base);
        }
        self.pos += 1;
        let paren = self.peek() == Some(&Tok::LParen);
        if paren {
            self.pos += 1;
        }
        let sign = match self.peek() {
            Some(Tok::Minus) => {
                self.pos += 1;
                -1
            }
            Some(Tok::Plus) => {
                self.pos += 1;
                1
            }
            _ => 1,
        };
        let n = match self.next() {
            Some(Tok::Int(n)) => n,
            _ => return Err(self.err("'^' must be followed by an integer exponent")),
        };
        if paren && self.next() != Some(Tok::RParen) {
            return Err(self.err("missing ')' after the exponent"));
        }
        Ok(base.pow(sign * n))
    }
    fn atom(&mut self) -> Result<Unit, UnitError> {
        match self.next() {
            Some(Tok::Sym(s)) => symbol(&s).ok_or_else(|| UnitError::UnknownUnit {
                unit: self.unit.to_string(),
                symbol: s,
            }),
            Some(Tok::Int(1)) => Ok(Unit::ONE),
            Some(Tok::LParen) => {
                let u = self.expr()?;
                if self.next() != Some(Tok::RParen) {
                    return Err(self.err("missing ')'"));
                }
                Ok(u)
            }
            Some(t) => Err(self.err(format!("expected a unit symbol, found {}", tok_text(&t)))),
            None => Err(self.err("expected a unit symbol at the end")),
        }
    }
}

fn tok_text(t: &Tok) -> String {
    match t {
        Tok::Sym(s) => format!("'{s}'"),
        Tok::Int(n) => format!("'{n}'"),
        Tok::Star => "'*'".into(),
        Tok::Slash => "'/'".into(),
        Tok::Caret => "'^'".into(),
        Tok::Minus => "'-'".into(),
        Tok::Plus => "'+'".into(),
        Tok::LParen => "'('".into(),
        Tok::RParen => "')'".into(),
        Tok::Space => "a space".into(),
    }
}

/// Parses a unit expression such as `g/cm^3` or `Pa s` (see the module grammar).
pub fn parse_unit(unit: &str) -> Result<Unit, UnitError> {
    let unit = unit.trim();
    let toks = tokenize(unit)?;
    let mut p = Parser { unit, toks, pos: 0 };
    let u = p.expr()?;
    match p.peek() {
        None => Ok(u),
        Some(t) => {
            let t = tok_text(t);
            Err(p.err(format!("unexpected {t}")))
        }
    }
}

/// Splits `"<number> <unit>"` into the number and the (trimmed, possibly empty) unit text.
fn split_number(text: &str) -> Result<(f64, &str), UnitError> {
    let s = text.trim();
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let mut nd = digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        nd += digits(&mut i);
    }
    if nd == 0 {
        return Err(UnitError::NoNumber {
            text: text.to_string(),
        });
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if digits(&mut j) > 0 {
            i = j;
        }
    }
    let x: f64 = s[..i].parse().map_err(|_| UnitError::NoNumber {
        text: text.to_string(),
    })?;
    if !x.is_finite() {
        return Err(UnitError::NotFinite {
            text: text.to_string(),
        });
    }
    Ok((x, s[i..].trim()))
}

/// Converts `value` in unit `unit` (dimension checked against `kind`) into `sys`.
fn convert(
    value: f64,
    unit: Unit,
    unit_text: &str,
    kind: Kind,
    sys: UnitSystem,
) -> Result<f64, UnitError> {
    if unit.dim != kind.dim() {
        return Err(UnitError::WrongDimension {
            expected: kind,
            unit: unit_text.to_string(),
            got: unit.dim,
        });
    }
    Ok(value * unit.si / sys.unit_in_si(unit.dim))
}

/// Reads `"<number> [unit]"` as a value of `kind` in the run's system `sys`.
///
/// Without a unit the number is taken in `sys` (the kind's [`Kind::default_unit`]). In the
/// nondimensional system any unit is an error; a dimensionless kind accepts only units whose
/// dimension cancels (`"1 mm/m"` = 0.001).
pub fn parse_quantity(text: &str, kind: Kind, sys: UnitSystem) -> Result<f64, UnitError> {
    let (x, unit_text) = split_number(text)?;
    if unit_text.is_empty() {
        return Ok(x);
    }
    if sys == UnitSystem::Nondimensional {
        return Err(UnitError::UnitInNondimensional {
            text: text.trim().to_string(),
        });
    }
    let unit = parse_unit(unit_text)?;
    convert(x, unit, unit_text, kind, sys)
}

/// Converts a value of `kind` from system `from` to system `to` (both dimensional).
pub fn convert_between(value: f64, kind: Kind, from: UnitSystem, to: UnitSystem) -> f64 {
    let d = kind.dim();
    value * from.unit_in_si(d) / to.unit_in_si(d)
}

/// A number with at most 6 significant digits, in exponent form when very small or large.
pub fn format_number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.5e}");
        let (mant, exp) = s.split_once('e').expect("exponent form");
        let mant = if mant.contains('.') {
            mant.trim_end_matches('0').trim_end_matches('.')
        } else {
            mant
        };
        format!("{mant}e{exp}")
    }
}

/// `value` (in `sys`) with the unit of `kind` appended, e.g. `"0.01 g/(cm s)"`; the string
/// parses back with [`parse_quantity`] (to 6 significant digits).
pub fn format(value: f64, kind: Kind, sys: UnitSystem) -> String {
    let n = format_number(value);
    match kind.default_unit(sys) {
        "" => n,
        u => format!("{n} {u}"),
    }
}

#[cfg(test)]
mod tests;
