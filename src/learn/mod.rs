//! Learned robot policies: SARL's value network, its imitation and reinforcement learning (burn).

pub mod sarl_training;
pub mod value_network;

pub use value_network::{ValueNetwork, ValueNetworkConfig};
