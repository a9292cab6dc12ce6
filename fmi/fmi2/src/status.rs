//! `fmi2Status` and `fmi2StatusKind` as Rust enums, converted from and to their C values.

use std::fmt;

use crate::abi::{fmi2Status, fmi2StatusKind};

/// `fmi2Status`.
///
/// The order of the variants is the C order and the escalation order: of two statuses the
/// greater one ([`Ord`], [`Status::escalate`]) is the worse (`OK` < `Warning` < `Discard` <
/// `Error` < `Fatal`; `Pending`, which only an asynchronous step returns, sorts last).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    /// `fmi2OK`.
    Ok = 0,
    /// `fmi2Warning`.
    Warning = 1,
    /// `fmi2Discard`.
    Discard = 2,
    /// `fmi2Error`.
    Error = 3,
    /// `fmi2Fatal`.
    Fatal = 4,
    /// `fmi2Pending`.
    Pending = 5,
}

impl Status {
    /// All six values in their C order.
    pub const ALL: [Status; 6] = [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
        Status::Pending,
    ];

    /// The status for a C value, `None` when out of range.
    pub fn from_raw(raw: fmi2Status) -> Option<Status> {
        usize::try_from(raw)
            .ok()
            .and_then(|i| Status::ALL.get(i).copied())
    }

    /// The C value.
    pub const fn as_raw(self) -> fmi2Status {
        self as fmi2Status
    }

    /// The worse of two statuses (see the type's docs).
    pub fn escalate(self, other: Status) -> Status {
        self.max(other)
    }

    /// The C name (`"fmi2OK"`, `"fmi2Warning"`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// Whether a call returning this status succeeded (`OK`, `Warning`, `Pending`).
    pub const fn is_success(self) -> bool {
        matches!(self, Status::Ok | Status::Warning | Status::Pending)
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `fmi2StatusKind`, the argument of the `fmi2Get*Status` functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StatusKind {
    /// `fmi2DoStepStatus`.
    DoStepStatus = 0,
    /// `fmi2PendingStatus`.
    PendingStatus = 1,
    /// `fmi2LastSuccessfulTime`.
    LastSuccessfulTime = 2,
    /// `fmi2Terminated`.
    Terminated = 3,
}

impl StatusKind {
    /// All four values in their C order.
    pub const ALL: [StatusKind; 4] = [
        StatusKind::DoStepStatus,
        StatusKind::PendingStatus,
        StatusKind::LastSuccessfulTime,
        StatusKind::Terminated,
    ];

    /// The kind for a C value, `None` when out of range.
    pub fn from_raw(raw: fmi2StatusKind) -> Option<StatusKind> {
        usize::try_from(raw)
            .ok()
            .and_then(|i| StatusKind::ALL.get(i).copied())
    }

    /// The C value.
    pub const fn as_raw(self) -> fmi2StatusKind {
        self as fmi2StatusKind
    }

    /// The C name (`"fmi2DoStepStatus"`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            StatusKind::DoStepStatus => "fmi2DoStepStatus",
            StatusKind::PendingStatus => "fmi2PendingStatus",
            StatusKind::LastSuccessfulTime => "fmi2LastSuccessfulTime",
            StatusKind::Terminated => "fmi2Terminated",
        }
    }
}

impl fmt::Display for StatusKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abi::*;

    #[test]
    fn c_values_round_trip() {
        for s in Status::ALL {
            assert_eq!(Status::from_raw(s.as_raw()), Some(s));
        }
        assert_eq!(Status::from_raw(-1), None);
        assert_eq!(Status::from_raw(6), None);
        assert_eq!(Status::Error.as_raw(), fmi2Error);
        assert_eq!(Status::Pending.as_raw(), fmi2Pending);
        for k in StatusKind::ALL {
            assert_eq!(StatusKind::from_raw(k.as_raw()), Some(k));
        }
        assert_eq!(StatusKind::from_raw(4), None);
        assert_eq!(StatusKind::Terminated.as_raw(), fmi2Terminated);
    }

    #[test]
    fn escalation_keeps_the_worse() {
        assert_eq!(Status::Ok.escalate(Status::Warning), Status::Warning);
        assert_eq!(Status::Error.escalate(Status::Discard), Status::Error);
        assert_eq!(Status::Fatal.escalate(Status::Error), Status::Fatal);
        assert!(Status::Warning.is_success() && !Status::Discard.is_success());
    }
}
