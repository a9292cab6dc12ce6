//! The FMI 2.0 status values and status kinds as the raw C `int`s the suite passes and checks,
//! their C names, and the five status inquiry functions.

/// `fmi2OK`.
pub const OK: i32 = 0;
/// `fmi2Warning`.
pub const WARNING: i32 = 1;
/// `fmi2Discard`.
pub const DISCARD: i32 = 2;
/// `fmi2Error`.
pub const ERROR: i32 = 3;
/// `fmi2Fatal`.
pub const FATAL: i32 = 4;

/// A successful call: `fmi2OK`, or `fmi2Warning` with a logged explanation.
pub const SUCCESS: &[i32] = &[OK, WARNING];

/// `fmi2StatusKind` values.
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED: i32 = 3;

/// The C name of a status value.
pub fn status_name(s: i32) -> String {
    match s {
        0 => "fmi2OK".into(),
        1 => "fmi2Warning".into(),
        2 => "fmi2Discard".into(),
        3 => "fmi2Error".into(),
        4 => "fmi2Fatal".into(),
        5 => "fmi2Pending".into(),
        other => format!("{other} (not an fmi2Status)"),
    }
}

/// "fmi2OK or fmi2Warning".
pub fn names(allowed: &[i32]) -> String {
    allowed
        .iter()
        .map(|s| status_name(*s))
        .collect::<Vec<_>>()
        .join(" or ")
}

/// The status inquiry functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusFunc {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

impl StatusFunc {
    pub const ALL: [StatusFunc; 5] = [
        StatusFunc::Status,
        StatusFunc::Real,
        StatusFunc::Integer,
        StatusFunc::Boolean,
        StatusFunc::String,
    ];

    pub fn name(self) -> &'static str {
        match self {
            StatusFunc::Status => "fmi2GetStatus",
            StatusFunc::Real => "fmi2GetRealStatus",
            StatusFunc::Integer => "fmi2GetIntegerStatus",
            StatusFunc::Boolean => "fmi2GetBooleanStatus",
            StatusFunc::String => "fmi2GetStringStatus",
        }
    }
}
