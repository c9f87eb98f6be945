//! Controllers for one tendon-driven joint (thesis ch. 4, sec. 4.3-4.4).
#![warn(missing_docs)]
