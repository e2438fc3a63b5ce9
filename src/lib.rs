//! EmpowerNav: CrowdNav-exact crowd simulation, robot navigation policies, and human empowerment.

pub mod orca;
