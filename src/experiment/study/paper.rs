//! The paper's published numbers, printed beside ours.

use crate::config::RobotPolicyKind;

/// The paper's success rates (Table II), for the report and success.csv; none for a policy the
/// paper did not run (an ONNX graph): an empty cell, a dash in the report.
pub fn paper_success(policy: RobotPolicyKind) -> Option<f64> {
    match policy {
        RobotPolicyKind::Orca => Some(0.456),
        RobotPolicyKind::SAC => Some(0.99),
        RobotPolicyKind::SARL => Some(0.44),
        RobotPolicyKind::Linear => Some(0.05),
        _ => None,
    }
}

/// The paper's Shapiro-Wilk results (Table III): W and p.
pub fn paper_shapiro(policy: RobotPolicyKind) -> Option<(f64, f64)> {
    match policy {
        RobotPolicyKind::Orca => Some((0.940, 2.5e-13)),
        RobotPolicyKind::SAC => Some((0.632, 2.4e-31)),
        RobotPolicyKind::SARL => Some((0.942, 5.2e-13)),
        RobotPolicyKind::Linear => Some((0.911, 1.5e-16)),
        _ => None,
    }
}

/// The paper's Kruskal-Wallis result across the four policies.
pub const PAPER_KRUSKAL: (f64, f64) = (1233.4, 8.9e-266);
