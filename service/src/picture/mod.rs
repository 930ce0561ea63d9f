//! Pictures people would rather look at than read: perception results drawn as PNG.

mod canvas;
mod perception;
mod plan;

pub use canvas::{PictureError, register_fonts};
pub use perception::perception_picture;
pub use plan::plan_picture;
