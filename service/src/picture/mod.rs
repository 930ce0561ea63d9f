//! Pictures people would rather look at than read: perception results drawn as PNG.

mod canvas;
mod perception;

pub use canvas::PictureError;
pub use perception::perception_picture;
