//! dexhand: whole-hand kinematics, SDLS-family inverse kinematics and tendon-driven joint
//! control for dexterous robot hands.
pub mod actuation;
pub mod control;
