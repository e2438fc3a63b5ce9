//! The paper's published numbers, printed beside ours.

use crate::config::RobotPolicyKind;

/// The paper's success rates (Table II), for the report and success.csv.
pub fn paper_success(policy: RobotPolicyKind) -> f64 {
    match policy {
        RobotPolicyKind::Orca => 0.456,
        RobotPolicyKind::Sac => 0.99,
        RobotPolicyKind::Sarl => 0.44,
        RobotPolicyKind::Linear => 0.05,
        // Not in the paper (an experiment runs the built-in policies).
        RobotPolicyKind::Onnx(_) => f64::NAN,
    }
}

/// The paper's Shapiro-Wilk results (Table III): W and p.
pub fn paper_shapiro(policy: RobotPolicyKind) -> (f64, f64) {
    match policy {
        RobotPolicyKind::Orca => (0.940, 2.5e-13),
        RobotPolicyKind::Sac => (0.632, 2.4e-31),
        RobotPolicyKind::Sarl => (0.942, 5.2e-13),
        RobotPolicyKind::Linear => (0.911, 1.5e-16),
        RobotPolicyKind::Onnx(_) => (f64::NAN, f64::NAN),
    }
}

/// The paper's Kruskal-Wallis result across the four policies.
pub const PAPER_KRUSKAL: (f64, f64) = (1233.4, 8.9e-266);
