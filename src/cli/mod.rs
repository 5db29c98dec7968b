//! Parts of the command line shared by several commands.

pub mod bag;
pub mod outputs;
pub mod replay;
pub mod viewer;
