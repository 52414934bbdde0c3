//! Wheel irregularities: measured profile (CSV), rounded flat, polygon.
//!
//! The irregularity `eps` is the radial depth of the wheel's deviation from a perfect circle,
//! in metres, positive where material is missing (a flat is positive), as docs/model.md
//! (section 2.1) defines it: the penetration is
//! `delta = z_r - z_w_contact - eps`. It is a function of the distance rolled `s` (m), periodic
//! with the circumference `2 pi r`; the wheel angle is `theta = s / r`, wrapped into
//! `[0, 2 pi)`. A [`WheelProfile`] sums the parts present: a [`MeasuredProfile`] (samples
//! read from a CSV file), a rounded [`WheelFlat`], a [`Polygon`] and a new (chord) flat
//! ([`ChordFlat`]).

use std::f64::consts::{PI, TAU};
use std::io::Read;
use std::path::Path;
use std::sync::Arc;

use super::flat::ChordFlat;
use crate::names::{ParamId, ParamNames, Side};

/// Largest file [`MeasuredProfile::from_file`] reads, bytes (64 MiB: a profile sampled every
/// 0.01 mrad is ~630 000 rows, ~20 MB).
pub const MAX_PROFILE_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Sanity bound on any profile deviation, flat depth or polygon amplitude, m. Measured wheel
/// out-of-roundness is tens to hundreds of micrometres and flats a few millimetres at most
/// (docs/parameters.md, section 3); 50 mm catches unit mistakes (mm or um read as m).
pub const MAX_DEVIATION: f64 = 0.05;

/// Why a profile could not be read or built. Every variant that concerns file content
/// names the source (file name) and, where there is one, the 1-based line.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ProfileError {
    /// The file could not be opened or read.
    #[error("cannot read wheel profile '{path}': {message}")]
    Io { path: String, message: String },
    /// The file is larger than [`MAX_PROFILE_FILE_BYTES`]; it was not read.
    #[error("wheel profile '{path}' is too large ({size} bytes, limit {limit} bytes)")]
    TooLarge { path: String, size: u64, limit: u64 },
    /// No header line: the text is empty or only comments and blank lines.
    #[error(
        "wheel profile '{source_name}': no header line found in {lines} line(s) (expected \
         'angle_rad,deviation_m', 'angle_deg,deviation_m' or 'arc_length_m,deviation_m')"
    )]
    MissingHeader { source_name: String, lines: usize },
    /// The header line does not name the two expected columns.
    #[error("wheel profile '{source_name}', line {line}: {message}")]
    Header {
        source_name: String,
        line: usize,
        message: String,
    },
    /// A data row is malformed or violates a rule (number of cells, number syntax,
    /// finiteness, range, ordering, the deviation bound).
    #[error("wheel profile '{source_name}', line {line}: {message}")]
    Parse {
        source_name: String,
        line: usize,
        message: String,
    },
    /// Fewer than two data rows; `line` is the last line of the text.
    #[error(
        "wheel profile '{source_name}': {rows} data row(s) up to line {line}, at least 2 \
         are needed"
    )]
    TooFewRows {
        source_name: String,
        rows: usize,
        line: usize,
    },
    /// A constructor argument is out of range.
    #[error("invalid wheel profile parameter {name} = {value}: {message}")]
    InvalidParameter {
        name: ProfileParam,
        value: f64,
        message: String,
    },
}

impl ProfileError {
    /// The message with the wheel's parameters spelled by `names` (the error concerns the
    /// wheel on `side`): an argument that is a wheel parameter is named as one.
    pub fn describe(&self, side: Side, names: &dyn ParamNames) -> String {
        match self {
            ProfileError::InvalidParameter {
                name,
                value,
                message,
            } => match name.wheel_param(side) {
                Some(id) => format!(
                    "invalid wheel profile parameter {} = {value}: {message}",
                    names.name(id)
                ),
                None => self.to_string(),
            },
            _ => self.to_string(),
        }
    }
}

/// The argument of a profile, flat, trajectory or filter constructor that
/// [`ProfileError::InvalidParameter`] refuses. `Display`: the argument's name
/// (`flat.depth`: the `depth` of the `flat` argument).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ProfileParam {
    /// The wheel's rolling radius.
    Radius,
    /// The sample arrays of a measured profile.
    Samples,
    /// A sample angle.
    Angle,
    /// A radial deviation.
    Deviation,
    FlatDepth,
    FlatLength,
    FlatPosition,
    /// The radius of the wheel a chord flat was cut into.
    FlatRadius,
    PolygonOrder,
    PolygonAmplitude,
    PolygonPhase,
    /// [`TrajectoryOptions::nodes`](super::trajectory::TrajectoryOptions).
    TrajectoryNodes,
    /// [`TrajectoryOptions::oversampling`](super::trajectory::TrajectoryOptions).
    TrajectoryOversampling,
    /// The period of a periodic curve.
    CurvePeriod,
    /// A value or slope of a periodic curve.
    CurveValue,
    /// The contact filter's half-length.
    ContactHalfLength,
    /// The contact filter's quadrature points.
    FilterPoints,
}

impl ProfileParam {
    /// The argument's name.
    pub fn name(self) -> &'static str {
        use ProfileParam::*;
        match self {
            Radius => "radius",
            Samples => "samples",
            Angle => "angle",
            Deviation => "deviation",
            FlatDepth => "flat.depth",
            FlatLength => "flat.length",
            FlatPosition => "flat.position",
            FlatRadius => "flat.radius",
            PolygonOrder => "polygon.order",
            PolygonAmplitude => "polygon.amplitude",
            PolygonPhase => "polygon.phase",
            TrajectoryNodes => "trajectory.nodes",
            TrajectoryOversampling => "trajectory.oversampling",
            CurvePeriod => "curve.period",
            CurveValue => "curve.value",
            ContactHalfLength => "half_length",
            FilterPoints => "points",
        }
    }

    /// The wheel parameter (of the wheel on `side`) the argument is made from, if it is
    /// one.
    pub fn wheel_param(self, side: Side) -> Option<ParamId> {
        use ProfileParam::*;
        Some(match self {
            Radius => ParamId::WheelRadius(side),
            FlatDepth => ParamId::FlatDepth(side),
            FlatLength => ParamId::FlatLength(side),
            FlatPosition => ParamId::FlatPosition(side),
            PolygonOrder => ParamId::PolygonOrder(side),
            PolygonAmplitude => ParamId::PolygonAmplitude(side),
            PolygonPhase => ParamId::PolygonPhase(side),
            _ => return None,
        })
    }
}

impl std::fmt::Display for ProfileParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Unit of the first CSV column.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FirstColumn {
    Radians,
    Degrees,
    ArcLength,
}

/// A measured wheel profile: deviations sampled at increasing angles in `[0, 2 pi)`,
/// interpolated linearly and periodically (the last sample connects to the first one at
/// `+ 2 pi`).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    /// Sample angles, rad, strictly increasing, in `[0, 2 pi)`.
    angles: Vec<f64>,
    /// Radial deviation at each angle, m, positive = material missing.
    deviations: Vec<f64>,
    /// Precomputed slope of segment `i` (from sample `i` to `i + 1`, the last one to sample
    /// 0 one turn on), m/rad: `(eps_{i+1} - eps_i) / (theta_{i+1} - theta_i)`, so the hot
    /// path multiplies instead of dividing.
    slopes: Vec<f64>,
    /// The same data laid out for the hot path, `n + 1` entries: entry `k` is the segment
    /// that starts at sample `k - 1` (entry 0: the segment from the last sample, one turn
    /// back, which covers angles before the first sample), so that "the number of samples
    /// at or before theta" indexes it directly and one lookup touches one cache line.
    segments: Vec<Segment>,
    /// `Some((theta_0, 1/h))` when the samples lie within `h/2` of a uniform grid
    /// `theta_0 + i h` (`h = (theta_{n-1} - theta_0)/(n - 1)`): the segment is then found in
    /// O(1) from `(theta - theta_0)/h` and corrected against the stored angles, giving exactly
    /// the segment of the binary search. `None`: binary search.
    grid: Option<(f64, f64)>,
}

/// One interpolation segment: left angle (rad), deviation there (m), slope (m/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    angle: f64,
    deviation: f64,
    slope: f64,
}

/// Opens `path` for reading so that opening cannot block: on Unix with `O_NONBLOCK` (a
/// FIFO with no writer would otherwise block `open` for ever); the caller then refuses
/// anything that is not a regular file, for which the flag changes nothing.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

impl MeasuredProfile {
    /// Completes validated samples with the lookup tables (segment slopes, grid detection).
    fn with_lookup(angles: Vec<f64>, deviations: Vec<f64>) -> Self {
        let n = angles.len();
        let slopes: Vec<f64> = (0..n)
            .map(|i| {
                let (a0, e0) = (angles[i], deviations[i]);
                let (a1, e1) = if i + 1 < n {
                    (angles[i + 1], deviations[i + 1])
                } else {
                    (angles[0] + TAU, deviations[0])
                };
                (e1 - e0) / (a1 - a0)
            })
            .collect();
        // theta_i = theta_0 + i h within h/2 for every sample: the index guess is then off
        // by at most one and the correction loops in `segment_index` run at most once.
        let theta0 = angles[0];
        let h = (angles[n - 1] - theta0) / (n - 1) as f64;
        let uniform = h > 0.0
            && angles
                .iter()
                .enumerate()
                .all(|(i, &a)| (a - (theta0 + i as f64 * h)).abs() < 0.5 * h);
        let grid = uniform.then_some((theta0, 1.0 / h));
        let segments = std::iter::once(Segment {
            angle: angles[n - 1] - TAU,
            deviation: deviations[n - 1],
            slope: slopes[n - 1],
        })
        .chain((0..n).map(|i| Segment {
            angle: angles[i],
            deviation: deviations[i],
            slope: slopes[i],
        }))
        .collect();
        Self {
            angles,
            deviations,
            slopes,
            segments,
            grid,
        }
    }

    /// `true` when the samples are (nearly) uniform and the O(1) lookup is in use.
    pub fn has_uniform_grid(&self) -> bool {
        self.grid.is_some()
    }

    /// Builds a profile from samples: `angles` in rad, strictly increasing, in `[0, 2 pi)`,
    /// `deviations` in m, finite, `|eps| < 0.05 m`; at least 2 samples of each, equally many.
    pub fn from_samples(angles: Vec<f64>, deviations: Vec<f64>) -> Result<Self, ProfileError> {
        let invalid = |name, value: f64, message: String| ProfileError::InvalidParameter {
            name,
            value,
            message,
        };
        if angles.len() != deviations.len() || angles.len() < 2 {
            return Err(invalid(
                ProfileParam::Samples,
                angles.len() as f64,
                format!(
                    "need at least 2 angles and as many deviations, got {} and {}",
                    angles.len(),
                    deviations.len()
                ),
            ));
        }
        for (i, (&a, &d)) in angles.iter().zip(&deviations).enumerate() {
            if !(a.is_finite() && (0.0..TAU).contains(&a)) {
                return Err(invalid(
                    ProfileParam::Angle,
                    a,
                    format!("sample {i} not in [0, 2 pi) rad"),
                ));
            }
            if i > 0 && a <= angles[i - 1] {
                return Err(invalid(
                    ProfileParam::Angle,
                    a,
                    format!("sample {i} not increasing"),
                ));
            }
            if !(d.is_finite() && d.abs() < MAX_DEVIATION) {
                return Err(invalid(
                    ProfileParam::Deviation,
                    d,
                    format!("sample {i} not finite with |deviation| < {MAX_DEVIATION} m"),
                ));
            }
        }
        Ok(Self::with_lookup(angles, deviations))
    }

    /// Parses a profile from CSV text.
    ///
    /// Format: optional `#` comment lines and blank lines anywhere; a header line naming the
    /// two columns, `angle_rad,deviation_m`, `angle_deg,deviation_m` or
    /// `arc_length_m,deviation_m` (arc length along the tread, converted to an angle with
    /// `wheel_radius`, m); then rows of two numbers. Rows strictly increasing in the first
    /// column, within one revolution (`[0, 2 pi)` rad, `[0, 360)` deg, `[0, 2 pi r)` m), at
    /// least 2 rows, all values finite, `|deviation| <` [`MAX_DEVIATION`]. `source_name`
    /// (usually the file name) appears in every error, with the 1-based line number.
    pub fn parse_csv(
        text: &str,
        source_name: &str,
        wheel_radius: f64,
    ) -> Result<Self, ProfileError> {
        let parse_err = |line: usize, message: String| ProfileError::Parse {
            source_name: source_name.to_string(),
            line,
            message,
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut column: Option<(FirstColumn, f64)> = None;
        let mut angles = Vec::new();
        let mut deviations = Vec::new();
        let mut previous_first = f64::NEG_INFINITY;
        let mut last_line = 0;
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            last_line = line;
            let content = raw.trim();
            if content.is_empty() || content.starts_with('#') {
                continue;
            }
            let Some((kind, scale)) = column else {
                column = Some(Self::parse_header(
                    content,
                    source_name,
                    line,
                    wheel_radius,
                )?);
                continue;
            };
            let cells: Vec<&str> = content.split(',').map(str::trim).collect();
            if cells.len() != 2 {
                return Err(parse_err(
                    line,
                    format!(
                        "expected 2 comma-separated numbers, found {} cell(s)",
                        cells.len()
                    ),
                ));
            }
            let number = |cell: &str, what: &str| -> Result<f64, ProfileError> {
                // The cell's text is not echoed: the file may be anything the path names.
                let v: f64 = cell.parse().map_err(|_| {
                    parse_err(
                        line,
                        format!(
                            "{what}: a cell of {} character(s) is not a number",
                            cell.chars().count()
                        ),
                    )
                })?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(parse_err(line, format!("{what} is not finite ({v})")))
                }
            };
            let first_name = match kind {
                FirstColumn::Radians => "angle_rad",
                FirstColumn::Degrees => "angle_deg",
                FirstColumn::ArcLength => "arc_length_m",
            };
            let first = number(cells[0], first_name)?;
            let deviation = number(cells[1], "deviation_m")?;
            // One revolution in the column's own unit: 2 pi rad, 360 deg, 2 pi r m.
            let revolution = match kind {
                FirstColumn::Radians => TAU,
                FirstColumn::Degrees => 360.0,
                FirstColumn::ArcLength => TAU * wheel_radius,
            };
            if !(0.0..revolution).contains(&first) {
                return Err(parse_err(
                    line,
                    format!("{first_name} = {first} lies outside one revolution [0, {revolution})"),
                ));
            }
            if first <= previous_first {
                return Err(parse_err(
                    line,
                    format!(
                        "{first_name} = {first} does not increase (previous row: \
                         {previous_first})"
                    ),
                ));
            }
            if deviation.abs() >= MAX_DEVIATION {
                return Err(parse_err(
                    line,
                    format!(
                        "|deviation_m| = {} m exceeds the sanity bound {MAX_DEVIATION} m \
                         (values must be in metres)",
                        deviation.abs()
                    ),
                ));
            }
            // theta = value * scale (1, pi/180 or 1/r); rounding must not reach 2 pi or
            // break the ordering.
            let theta = first * scale;
            if theta >= TAU || angles.last().is_some_and(|&a| theta <= a) {
                return Err(parse_err(
                    line,
                    format!("{first_name} = {first} converts to {theta} rad, not usable"),
                ));
            }
            previous_first = first;
            angles.push(theta);
            deviations.push(deviation);
        }
        if column.is_none() {
            return Err(ProfileError::MissingHeader {
                source_name: source_name.to_string(),
                lines: last_line,
            });
        }
        if angles.len() < 2 {
            return Err(ProfileError::TooFewRows {
                source_name: source_name.to_string(),
                rows: angles.len(),
                line: last_line,
            });
        }
        Ok(Self::with_lookup(angles, deviations))
    }

    /// Parses the header line: the first column's unit and its factor to radians.
    fn parse_header(
        content: &str,
        source_name: &str,
        line: usize,
        wheel_radius: f64,
    ) -> Result<(FirstColumn, f64), ProfileError> {
        let header_err = |message: String| ProfileError::Header {
            source_name: source_name.to_string(),
            line,
            message,
        };
        let names: Vec<String> = content
            .split(',')
            .map(|c| c.trim().to_ascii_lowercase())
            .collect();
        let expected = "expected 'angle_rad,deviation_m', 'angle_deg,deviation_m' or \
                        'arc_length_m,deviation_m'";
        // The header's text is not echoed (the file may be anything the path names).
        if names.len() != 2 {
            return Err(header_err(format!(
                "bad header: {} comma-separated column name(s), {expected}",
                names.len()
            )));
        }
        if names[1] != "deviation_m" {
            return Err(header_err(format!(
                "bad header: the second column is not named deviation_m; {expected}"
            )));
        }
        match names[0].as_str() {
            "angle_rad" => Ok((FirstColumn::Radians, 1.0)),
            // theta = deg * pi / 180
            "angle_deg" => Ok((FirstColumn::Degrees, PI / 180.0)),
            // theta = s / r
            "arc_length_m" => {
                if wheel_radius.is_finite() && wheel_radius > 0.0 {
                    Ok((FirstColumn::ArcLength, 1.0 / wheel_radius))
                } else {
                    Err(header_err(format!(
                        "arc_length_m needs a wheel radius > 0 m to convert, got {wheel_radius}"
                    )))
                }
            }
            _ => Err(header_err(format!(
                "bad header: the first column is not named angle_rad, angle_deg or \
                 arc_length_m; {expected}"
            ))),
        }
    }

    /// Reads and parses a CSV profile file ([`MeasuredProfile::parse_csv`]; the source name
    /// in errors is the path). Only regular files are read, opened so that nothing can
    /// block (a FIFO, device, socket or directory is refused with a message); files larger
    /// than [`MAX_PROFILE_FILE_BYTES`] are refused before being read whole; text that is
    /// not UTF-8 is an error naming the line. Errors give the line and the reason, never
    /// the file's content.
    pub fn from_file(path: &Path, wheel_radius: f64) -> Result<Self, ProfileError> {
        let name = path.display().to_string();
        let io_err = |e: std::io::Error| ProfileError::Io {
            path: name.clone(),
            message: e.to_string(),
        };
        let too_large = |size| ProfileError::TooLarge {
            path: name.clone(),
            size,
            limit: MAX_PROFILE_FILE_BYTES,
        };
        let file = open_nonblocking(path).map_err(io_err)?;
        let meta = file.metadata().map_err(io_err)?;
        if !meta.is_file() {
            let kind = if meta.is_dir() {
                "a directory"
            } else {
                "not a regular file (a FIFO, socket or device)"
            };
            return Err(ProfileError::Io {
                path: name.clone(),
                message: format!("is {kind}; only regular files are read"),
            });
        }
        if meta.len() > MAX_PROFILE_FILE_BYTES {
            return Err(too_large(meta.len()));
        }
        // `take` also bounds files whose metadata reports no size (pipes, /dev/zero).
        let mut bytes = Vec::new();
        file.take(MAX_PROFILE_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(io_err)?;
        if bytes.len() as u64 > MAX_PROFILE_FILE_BYTES {
            return Err(too_large(bytes.len() as u64));
        }
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            let offset = e.valid_up_to();
            let line = 1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count();
            ProfileError::Parse {
                source_name: name.clone(),
                line,
                message: format!("not UTF-8 text (invalid byte at offset {offset})"),
            }
        })?;
        Self::parse_csv(text, &name, wheel_radius)
    }

    /// Number of samples (>= 2).
    pub fn len(&self) -> usize {
        self.angles.len()
    }

    /// Always `false`: a profile has at least 2 samples.
    pub fn is_empty(&self) -> bool {
        self.angles.is_empty()
    }

    /// Sample angles, rad, strictly increasing in `[0, 2 pi)`.
    pub fn angles(&self) -> &[f64] {
        &self.angles
    }

    /// Sample deviations, m.
    pub fn deviations(&self) -> &[f64] {
        &self.deviations
    }

    /// The number of samples at or before `theta` (in `[0, 2 pi)`, or NaN: then 0), i.e.
    /// the binary search `partition_point(|a| a <= theta)`. On a uniform grid the guess
    /// `floor((theta - theta_0)/h) + 1` is off by at most one and the correction loops
    /// make it exact (`grid_lookup_equals_binary_search`).
    #[inline]
    fn samples_at_or_before(&self, theta: f64) -> usize {
        let Some((theta0, inv_h)) = self.grid else {
            return self.angles.partition_point(|&a| a <= theta);
        };
        let n = self.angles.len();
        let segments = &self.segments[..=n];
        // Clamped to [0, n] in floating point first (`max` maps NaN to 0), then truncated:
        // for q >= -1 that is floor(q) + 1, and q < 0 (before the first sample) gives 0
        // as it must. The i64 conversion is a single instruction on x86-64, the usize one
        // is not.
        let q = (theta - theta0) * inv_h;
        let mut k = (q + 1.0).max(0.0).min(n as f64) as i64 as usize;
        // segments[k].angle is sample k - 1 (k >= 1), segments[k + 1].angle sample k.
        while k > 0 && segments[k].angle > theta {
            k -= 1;
        }
        while k < n && segments[k + 1].angle <= theta {
            k += 1;
        }
        k
    }

    /// The interpolation segment containing `theta` (already wrapped into `[0, 2 pi)`):
    /// `(theta_left, eps_left, slope)`, with `theta_left <= theta < theta_right` after
    /// unwrapping by 2 pi where the segment crosses 0 (the left end is then one turn back).
    #[inline]
    fn segment(&self, theta: f64) -> (f64, f64, f64) {
        let s = self.segments[self.samples_at_or_before(theta)];
        (s.angle, s.deviation, s.slope)
    }

    /// [`MeasuredProfile::deviation_at_angle`] for `theta` already in `[0, 2 pi)` (or
    /// NaN, which gives NaN): the hot path.
    #[inline]
    fn deviation_in_range(&self, theta: f64) -> f64 {
        let s = &self.segments[self.samples_at_or_before(theta)];
        s.deviation + s.slope * (theta - s.angle)
    }

    /// Deviation at wheel angle `theta` (rad, any value; wrapped into `[0, 2 pi)`), m:
    /// periodic linear interpolation, `eps = eps_l + (theta - theta_l) (eps_r - eps_l) /
    /// (theta_r - theta_l)`, the quotient precomputed per segment. Exact at the samples. NaN
    /// for a non-finite angle. O(1) on a uniform grid, else O(log n); no allocation.
    #[inline]
    pub fn deviation_at_angle(&self, theta: f64) -> f64 {
        if !theta.is_finite() {
            return f64::NAN;
        }
        let theta = wrap_angle(theta);
        let (a0, e0, slope) = self.segment(theta);
        e0 + slope * (theta - a0)
    }

    /// d eps / d theta at `theta` (m/rad): the slope of the segment containing it (at a
    /// sample, the segment to its right).
    #[inline]
    pub fn slope_at_angle(&self, theta: f64) -> f64 {
        if !theta.is_finite() {
            return f64::NAN;
        }
        self.segment(wrap_angle(theta)).2
    }

    /// Mean deviation over one revolution, m: the exact integral of the periodic linear
    /// interpolant, `1/(2 pi) sum (eps_i + eps_{i+1})/2 (theta_{i+1} - theta_i)`.
    pub fn mean(&self) -> f64 {
        let n = self.angles.len();
        let mut integral = 0.0;
        for i in 0..n {
            let (a0, e0, a1, e1) = if i + 1 < n {
                (
                    self.angles[i],
                    self.deviations[i],
                    self.angles[i + 1],
                    self.deviations[i + 1],
                )
            } else {
                (
                    self.angles[i],
                    self.deviations[i],
                    self.angles[0] + TAU,
                    self.deviations[0],
                )
            };
            integral += 0.5 * (e0 + e1) * (a1 - a0);
        }
        integral / TAU
    }

    /// Largest minus smallest sample deviation, m (= that of the interpolant).
    pub fn peak_to_peak(&self) -> f64 {
        let max = self.deviations.iter().copied().fold(f64::MIN, f64::max);
        let min = self.deviations.iter().copied().fold(f64::MAX, f64::min);
        max - min
    }
}

/// `floor(q)` for `|q| < 2^53` without the libm call (baseline x86-64 has no `roundsd`):
/// truncate, then step down for negative non-integers. Bit-identical to `q.floor()` there.
#[inline]
fn floor_small(q: f64) -> f64 {
    let t = q as i64 as f64;
    if t > q {
        t - 1.0
    } else {
        t
    }
}

/// Wraps an angle into `[0, 2 pi)`.
#[inline]
fn wrap_angle(theta: f64) -> f64 {
    // Fast path: the hot path passes angles already in range (fmod costs ~20 ns).
    if (0.0..TAU).contains(&theta) {
        return theta;
    }
    let w = theta.rem_euclid(TAU);
    // rem_euclid may round up to 2 pi itself for tiny negative inputs.
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// A rounded (haversine) wheel flat (docs/parameters.md, section 3):
/// `eps(x) = (d/2)(1 - cos(2 pi x / L))` for `x` in `[0, L]` along the tread, `x` measured
/// from the flat's start, zero elsewhere; centred at wheel angle `position`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelFlat {
    /// Depth `d` at the centre, m (>= 0, < 0.05). No default; 0.3 mm is a moderate flat,
    /// 1-2 mm a severe one.
    pub depth: f64,
    /// Length `L` along the tread, m (>= 0, < circumference). 0 = derived from the depth
    /// as `L = sqrt(16 r d)`, a flat worn round after forming (docs/parameters.md).
    pub length: f64,
    /// Wheel angle of the flat's centre, rad (any finite value; wrapped).
    pub position: f64,
}

impl WheelFlat {
    /// The flat's length for a wheel of radius `radius` (m): `length`, or
    /// `L = sqrt(16 r d)` when `length` is 0.
    pub fn effective_length(&self, radius: f64) -> f64 {
        if self.length > 0.0 {
            self.length
        } else {
            (16.0 * radius * self.depth).sqrt()
        }
    }
}

/// Polygonal out-of-roundness: `eps = amplitude cos(order theta - phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polygon {
    /// Harmonic order (lobes per revolution), >= 1. Metro wheels: 6-8 in > 70 % of cases
    /// (Shock and Vibration 2019, article 1538273; docs/parameters.md).
    pub order: u32,
    /// Radial amplitude, m (finite, |a| < 0.05). Typical: tens of micrometres.
    pub amplitude: f64,
    /// Phase, rad (finite): the deviation peaks at `theta = phase / order`.
    pub phase: f64,
}

/// One wheel's irregularity: the sum of the parts present (measured + flat + polygon).
///
/// All fields are public and nothing is cached from them, so changing a field (e.g. a
/// tunable flat depth) takes effect at once; [`WheelProfile::new`] validates them, a field
/// set directly is the caller's responsibility (an invalid value yields NaN, not a panic).
#[derive(Debug, Clone, PartialEq)]
pub struct WheelProfile {
    /// Nominal rolling radius r, m (> 0). Default for the metro wheel: 0.43 m
    /// (docs/parameters.md).
    pub radius: f64,
    /// Measured (sampled) deviation, shared between wheels or instances without copying.
    pub measured: Option<Arc<MeasuredProfile>>,
    /// Rounded flat, if any.
    pub flat: Option<WheelFlat>,
    /// Polygonal wear, if any.
    pub polygon: Option<Polygon>,
    /// New, sharp-edged (chord) flat, if any ([`WheelProfile::with_chord_flat`]).
    pub chord_flat: Option<ChordFlat>,
    /// 1/r, 1/m: the wheel angle is a product on the hot path.
    inverse_radius: f64,
}

impl WheelProfile {
    /// Builds and validates a profile: `radius` finite > 0; a flat's depth in
    /// `[0, 0.05)` m, length finite >= 0 (0 = `sqrt(16 r d)`), effective length below the
    /// circumference, position finite; a polygon's order >= 1, amplitude finite with
    /// `|a| < 0.05` m, phase finite.
    pub fn new(
        radius: f64,
        measured: Option<Arc<MeasuredProfile>>,
        flat: Option<WheelFlat>,
        polygon: Option<Polygon>,
    ) -> Result<Self, ProfileError> {
        let invalid = |name, value, message: &str| ProfileError::InvalidParameter {
            name,
            value,
            message: message.to_string(),
        };
        if !(radius.is_finite() && radius > 0.0) {
            return Err(invalid(
                ProfileParam::Radius,
                radius,
                "must be finite and > 0 m",
            ));
        }
        let circumference = TAU * radius;
        if let Some(f) = flat {
            if !(f.depth.is_finite() && (0.0..MAX_DEVIATION).contains(&f.depth)) {
                return Err(invalid(
                    ProfileParam::FlatDepth,
                    f.depth,
                    "must be in [0, 0.05) m",
                ));
            }
            if !(f.length.is_finite() && f.length >= 0.0) {
                return Err(invalid(
                    ProfileParam::FlatLength,
                    f.length,
                    "must be finite and >= 0 m",
                ));
            }
            if !f.position.is_finite() {
                return Err(invalid(
                    ProfileParam::FlatPosition,
                    f.position,
                    "must be finite (rad)",
                ));
            }
            let length = f.effective_length(radius);
            if length >= circumference {
                return Err(invalid(
                    ProfileParam::FlatLength,
                    length,
                    "the flat must be shorter than the wheel's circumference 2 pi r",
                ));
            }
        }
        if let Some(p) = polygon {
            if p.order == 0 {
                return Err(invalid(ProfileParam::PolygonOrder, 0.0, "must be >= 1"));
            }
            if !(p.amplitude.is_finite() && p.amplitude.abs() < MAX_DEVIATION) {
                return Err(invalid(
                    ProfileParam::PolygonAmplitude,
                    p.amplitude,
                    "must be finite with |amplitude| < 0.05 m",
                ));
            }
            if !p.phase.is_finite() {
                return Err(invalid(
                    ProfileParam::PolygonPhase,
                    p.phase,
                    "must be finite (rad)",
                ));
            }
        }
        Ok(Self {
            radius,
            measured,
            flat,
            polygon,
            chord_flat: None,
            inverse_radius: 1.0 / radius,
        })
    }

    /// The profile with a new (chord) flat added to its parts; the flat must be cut into a
    /// wheel of this profile's radius.
    pub fn with_chord_flat(mut self, flat: ChordFlat) -> Result<Self, ProfileError> {
        if flat.radius() != self.radius {
            return Err(ProfileError::InvalidParameter {
                name: ProfileParam::FlatRadius,
                value: flat.radius(),
                message: format!("a chord flat of the wheel of radius {} m", self.radius),
            });
        }
        self.chord_flat = Some(flat);
        Ok(self)
    }

    /// `true` when no part is present: a perfectly round wheel, `eps = 0` everywhere.
    #[inline(always)]
    pub fn is_round(&self) -> bool {
        self.measured.is_none()
            && self.flat.is_none()
            && self.polygon.is_none()
            && self.chord_flat.is_none()
    }

    /// A perfectly round wheel: `eps = 0` everywhere. `radius` in m; a non-finite or
    /// non-positive radius is kept as given (the profile is still 0 everywhere, and
    /// [`WheelProfile::circumference`] reports it).
    pub fn smooth(radius: f64) -> Self {
        Self {
            radius,
            measured: None,
            flat: None,
            polygon: None,
            chord_flat: None,
            inverse_radius: 1.0 / radius,
        }
    }

    /// Circumference 2 pi r, m.
    pub fn circumference(&self) -> f64 {
        TAU * self.radius
    }

    /// `s` wrapped into one revolution `[0, C)`, `C = 2 pi r`, m.
    #[inline]
    fn wrap_distance(s: f64, c: f64) -> f64 {
        if (0.0..c).contains(&s) {
            return s;
        }
        // Within a few thousand turns floor-based wrapping is as exact as fmod and far
        // cheaper; beyond, fall back to fmod.
        if s.abs() < 1e4 * c {
            let w = s - c * floor_small(s / c);
            if (0.0..c).contains(&w) {
                return w;
            }
        }
        let w = s.rem_euclid(c);
        if w >= c {
            0.0
        } else {
            w
        }
    }

    /// The wheel angle `theta = s / r` (rad) after rolling `s` m, wrapped into `[0, 2 pi)`:
    /// one division, then `theta - 2 pi floor(theta / 2 pi)` with the floor by a
    /// multiplication (fmod only far out, where that could round outside the range).
    #[inline]
    fn wheel_angle(&self, distance_rolled: f64) -> f64 {
        let raw = distance_rolled * self.inverse_radius;
        if (0.0..TAU).contains(&raw) {
            return raw;
        }
        if raw.abs() < 1e12 {
            let w = raw - TAU * floor_small(raw * (1.0 / TAU));
            if (0.0..TAU).contains(&w) {
                return w;
            }
        }
        wrap_angle(raw)
    }

    /// The flat's contribution `(eps, d eps/ds)` at `s_wrapped` (in `[0, C)`).
    #[inline]
    fn flat_at(&self, s_wrapped: f64, c: f64) -> (f64, f64) {
        let Some(f) = self.flat else {
            return (0.0, 0.0);
        };
        let length = f.effective_length(self.radius);
        if !(f.depth > 0.0 && length > 0.0) {
            return (0.0, 0.0);
        }
        // Signed arc distance u from the flat's centre, wrapped into [-C/2, C/2).
        let mut u = s_wrapped - wrap_angle(f.position) * self.radius;
        if u >= 0.5 * c {
            u -= c;
        } else if u < -0.5 * c {
            u += c;
        }
        if u.abs() >= 0.5 * length {
            return (0.0, 0.0);
        }
        let wavenumber = TAU / length;
        let (sin, cos) = (wavenumber * u).sin_cos();
        // eps = (d/2)(1 - cos(2 pi x / L)) with x = u + L/2, i.e. (d/2)(1 + cos(2 pi u / L));
        // d eps/ds = -(d/2)(2 pi / L) sin(2 pi u / L)
        (
            0.5 * f.depth * (1.0 + cos),
            -0.5 * f.depth * wavenumber * sin,
        )
    }

    /// The irregularity `eps(s)` after rolling `s` m (docs/model.md, section 2.1: radial depth of the
    /// profile deviation, positive = material missing), m. Periodic in `2 pi r`; NaN for a
    /// non-finite `s`. Hot path: a few flops, one binary search, no allocation.
    #[inline(always)]
    pub fn radial_deviation(&self, distance_rolled: f64) -> f64 {
        if self.is_round() {
            return 0.0;
        }
        if !distance_rolled.is_finite() {
            return f64::NAN;
        }
        // theta = s / r, wrapped into [0, 2 pi)
        let theta = self.wheel_angle(distance_rolled);
        let mut eps = 0.0;
        if let Some(m) = &self.measured {
            // `wheel_angle` returns [0, 2 pi) for finite s.
            eps += m.deviation_in_range(theta);
        }
        if let Some(p) = &self.polygon {
            // eps = a cos(k theta - phase)
            eps += p.amplitude * (f64::from(p.order) * theta - p.phase).cos();
        }
        if self.flat.is_some() {
            let c = self.circumference();
            eps += self.flat_at(Self::wrap_distance(distance_rolled, c), c).0;
        }
        if let Some(f) = &self.chord_flat {
            eps += f.deviation_at_angle(theta);
        }
        eps
    }

    /// `d eps / d s` (m/m) at `s`: for output derivatives (e.g. the irregularity's rate
    /// `v d eps/ds`). The measured part is piecewise constant (segment slope / r; at a
    /// sample, the segment to its right); the polygon gives `-a k sin(k theta - phase) / r`,
    /// the flat `-(pi d / L) sin(2 pi u / L)` inside it.
    pub fn slope(&self, distance_rolled: f64) -> f64 {
        if self.is_round() {
            return 0.0;
        }
        if !distance_rolled.is_finite() {
            return f64::NAN;
        }
        let theta = self.wheel_angle(distance_rolled);
        let mut slope = 0.0;
        if let Some(m) = &self.measured {
            // d eps/ds = (d eps/d theta) / r
            slope += m.slope_at_angle(theta) / self.radius;
        }
        if let Some(p) = &self.polygon {
            // d/ds a cos(k s/r - phase) = -a k sin(k theta - phase) / r
            let k = f64::from(p.order);
            slope -= p.amplitude * k * (k * theta - p.phase).sin() / self.radius;
        }
        if self.flat.is_some() {
            let c = self.circumference();
            slope += self.flat_at(Self::wrap_distance(distance_rolled, c), c).1;
        }
        if let Some(f) = &self.chord_flat {
            // d eps/ds = (d eps/d theta) / r (0 exactly at an edge).
            slope += f.deviation_and_slope_at_angle(theta).1 / self.radius;
        }
        slope
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_stays_in_range() {
        for theta in [-1e-300, -TAU, 0.0, TAU, 3.0 * TAU + 0.5, -1e6] {
            let w = wrap_angle(theta);
            assert!((0.0..TAU).contains(&w), "{theta} -> {w}");
        }
    }

    #[test]
    fn floor_small_is_floor() {
        for q in [
            0.0,
            -0.0,
            0.5,
            1.0,
            2.999_999,
            -0.5,
            -1.0,
            -2.000_001,
            1e15 + 0.5,
            -7.25,
        ] {
            assert_eq!(floor_small(q), q.floor(), "{q}");
        }
    }

    /// The O(1) grid lookup returns the binary search's segment everywhere, on the uniform
    /// grid it is meant for, on a jittered one (still detected) and on an irregular one
    /// (not detected: binary search), including the samples themselves and the wrap.
    #[test]
    fn grid_lookup_equals_binary_search() {
        let n = 720;
        let h = TAU / n as f64;
        let jitter = |i: usize| 0.3 * h * ((i * 7919 % 13) as f64 / 13.0 - 0.5);
        let cases = [
            ((0..n).map(|i| i as f64 * h).collect::<Vec<_>>(), true),
            (
                (0..n)
                    .map(|i| 0.01 + i as f64 * h * 0.99 + jitter(i))
                    .collect(),
                true,
            ),
            (
                (0..n)
                    .map(|i| TAU * (i as f64 / n as f64).powi(2))
                    .collect(),
                false,
            ),
        ];
        for (angles, uniform) in cases {
            let dev: Vec<f64> = angles.iter().map(|a| 1e-4 * (3.0 * a).sin()).collect();
            let p = MeasuredProfile::from_samples(angles.clone(), dev.clone()).unwrap();
            assert_eq!(p.has_uniform_grid(), uniform);
            let mut probes: Vec<f64> = angles.clone();
            probes.extend((0..5000).map(|k| TAU * (k as f64 + 0.37) / 5000.0));
            probes.extend([0.0, 1e-300, TAU - 1e-15, angles[0], angles[n - 1]]);
            for &theta in &probes {
                let expected = angles.partition_point(|&a| a <= theta);
                assert_eq!(p.samples_at_or_before(theta), expected, "theta = {theta}");
                // Interpolation against the textbook formula, to rounding.
                let k = expected;
                let (a0, e0, a1, e1) = if k == 0 {
                    (angles[n - 1] - TAU, dev[n - 1], angles[0], dev[0])
                } else if k == n {
                    (angles[n - 1], dev[n - 1], angles[0] + TAU, dev[0])
                } else {
                    (angles[k - 1], dev[k - 1], angles[k], dev[k])
                };
                let textbook = e0 + (e1 - e0) * (theta - a0) / (a1 - a0);
                let got = p.deviation_at_angle(theta);
                assert!(
                    (got - textbook).abs() <= 1e-19,
                    "theta {theta}: {got} vs {textbook}"
                );
            }
        }
    }

    #[test]
    fn wheel_angle_wraps_like_the_distance() {
        let p = WheelProfile::smooth(0.43);
        let c = p.circumference();
        for s in [
            0.0,
            1.0,
            c,
            3.5 * c,
            1234.567,
            -0.1,
            -7.0 * c - 0.3,
            2e5,
            1e13,
        ] {
            let theta = p.wheel_angle(s);
            assert!((0.0..TAU).contains(&theta), "{s} -> {theta}");
            // Same angle as wrapping the distance first, to rounding of s.
            let reference = WheelProfile::wrap_distance(s, c) / 0.43;
            let diff = (theta - reference).abs();
            let diff = diff.min(TAU - diff);
            assert!(
                diff <= 4.0 * f64::EPSILON * (s.abs() / 0.43).max(1.0),
                "{s}: {diff:e}"
            );
        }
    }

    #[test]
    fn smooth_is_zero() {
        let p = WheelProfile::smooth(0.43);
        assert_eq!(p.radial_deviation(1.234), 0.0);
        assert_eq!(p.slope(-7.0), 0.0);
        assert!((p.circumference() - TAU * 0.43).abs() < 1e-15);
    }

    #[test]
    fn validation() {
        let flat = |depth, length| {
            Some(WheelFlat {
                depth,
                length,
                position: 0.0,
            })
        };
        assert!(WheelProfile::new(0.0, None, None, None).is_err());
        assert!(WheelProfile::new(0.43, None, flat(-1e-4, 0.0), None).is_err());
        assert!(WheelProfile::new(0.43, None, flat(1e-4, -1.0), None).is_err());
        assert!(WheelProfile::new(0.43, None, flat(1e-4, 3.0), None).is_err());
        assert!(WheelProfile::new(0.43, None, flat(0.1, 0.0), None).is_err());
        let poly = |order, amplitude| {
            Some(Polygon {
                order,
                amplitude,
                phase: 0.0,
            })
        };
        assert!(WheelProfile::new(0.43, None, None, poly(0, 1e-5)).is_err());
        assert!(WheelProfile::new(0.43, None, None, poly(7, f64::NAN)).is_err());
        assert!(WheelProfile::new(0.43, None, None, poly(7, 5e-5)).is_ok());
        assert!(MeasuredProfile::from_samples(vec![0.0, 0.0], vec![0.0, 0.0]).is_err());
        assert!(MeasuredProfile::from_samples(vec![0.0, 7.0], vec![0.0, 0.0]).is_err());
        assert!(MeasuredProfile::from_samples(vec![0.0, 1.0], vec![0.0, 0.06]).is_err());
        assert!(MeasuredProfile::from_samples(vec![0.0, 1.0], vec![0.0, 1e-4]).is_ok());
    }
}
