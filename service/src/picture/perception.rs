//! The picture of one perception: the camera image with each object's box projected and
//! labelled, beside a top view of the support frame.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{PictureError, colour_of, draw_label, register_fonts};
use crate::math::Point2;
use crate::perception::{CameraCloud, Intrinsics, Perception, estimate_intrinsics};

const TOP: u32 = 480;

/// The camera image as RGB bytes: the cloud's colour, or depth shading.
fn camera_image(cloud: &CameraCloud, intrinsics: &Intrinsics) -> Vec<u8> {
    let (w, h) = (intrinsics.width, intrinsics.height);
    let mut image = vec![40u8; w * h * 3];
    let shade = |z: f32| (255.0 * (1.0 - ((z - 0.4) / 2.0).clamp(0.0, 1.0))) as u8;
    if cloud.is_organized() && cloud.width == w {
        for (i, p) in cloud.points.iter().enumerate() {
            let rgb = match (&cloud.colours, p.z.is_finite()) {
                (Some(c), true) => c[i],
                // No depth there: the colour, dimmed, so holes show.
                (Some(c), false) => [c[i][0] / 4 + 20, c[i][1] / 4 + 20, c[i][2] / 4 + 20],
                (None, true) => [shade(p.z); 3],
                (None, false) => [40; 3],
            };
            image[i * 3..i * 3 + 3].copy_from_slice(&rgb);
        }
    } else {
        for (i, p) in cloud.points.iter().enumerate() {
            if let Some((u, v)) = intrinsics.project(p)
                && (0.0..w as f32).contains(&u)
                && (0.0..h as f32).contains(&v)
            {
                let at = (v as usize * w + u as usize) * 3;
                let rgb = cloud.colours.as_ref().map_or([shade(p.z); 3], |c| c[i]);
                image[at..at + 3].copy_from_slice(&rgb);
            }
        }
    }
    image
}

/// Writes the picture of `perception` (of `cloud`) to `path` as PNG.
pub fn perception_picture(
    path: &Path,
    cloud: &CameraCloud,
    perception: &Perception,
) -> Result<(), PictureError> {
    register_fonts();
    let intrinsics = estimate_intrinsics(cloud).unwrap_or(Intrinsics::KINECT);
    let (w, h) = (intrinsics.width as u32, intrinsics.height as u32);
    let fail = |e: String| PictureError::Draw {
        path: path.to_path_buf(),
        message: e,
    };
    let root = BitMapBackend::new(path, (w + TOP, h.max(TOP))).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let (left, right) = root.split_horizontally(w);
    let image = camera_image(cloud, &intrinsics);
    let bitmap = BitMapElement::with_owned_buffer((0, 0), (w, h), image)
        .ok_or_else(|| fail("image buffer size".into()))?;
    left.draw(&bitmap).map_err(|e| fail(e.to_string()))?;

    // Boxes projected into the image: 12 edges each.
    const EDGES: [(usize, usize); 12] = [
        (0, 1),
        (1, 2),
        (2, 3),
        (3, 0),
        (4, 5),
        (5, 6),
        (6, 7),
        (7, 4),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];
    for o in &perception.objects {
        let colour = colour_of(o.id as usize);
        let pixels: Vec<Option<(i32, i32)>> = o
            .corners()
            .iter()
            .map(|c| {
                intrinsics
                    .project(&perception.frame.to_camera(c))
                    .map(|(u, v)| (u as i32, v as i32))
            })
            .collect();
        for (a, b) in EDGES {
            if let (Some(pa), Some(pb)) = (pixels[a], pixels[b]) {
                left.draw(&PathElement::new(vec![pa, pb], colour.stroke_width(2)))
                    .map_err(|e| fail(e.to_string()))?;
            }
        }
        if let Some(Some(top)) = pixels.get(4) {
            let kind = if o.graspable { "grasp" } else { "push" };
            draw_label(&left, (top.0, top.1 - 18), &format!("{} {kind}", o.id), colour)
                .map_err(|e| fail(e.to_string()))?;
        }
    }

    // Top view of the support frame.
    let (lo, hi) = perception.extent;
    let camera = perception.frame.camera_in_support();
    let span = (hi.x - lo.x).max(hi.y - camera.y.min(lo.y)).max(0.1) * 1.1;
    let cx = (lo.x + hi.x) / 2.0;
    let y0 = camera.y.min(lo.y) - 0.05;
    let mut chart = ChartBuilder::on(&right)
        .caption("top view (support frame)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d((cx - span / 2.0)..(cx + span / 2.0), y0..(y0 + span))
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m), away from camera")
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(lo.x, lo.y), (hi.x, hi.y)],
            RGBColor(200, 230, 200).filled(),
        )))
        .map_err(|e| fail(e.to_string()))?;
    chart
        .draw_series(std::iter::once(Circle::new(
            (camera.x, camera.y),
            5,
            BLACK.filled(),
        )))
        .map_err(|e| fail(e.to_string()))?;
    for o in &perception.objects {
        let colour = colour_of(o.id as usize);
        let mut corners: Vec<(f32, f32)> = o
            .footprint()
            .corners()
            .iter()
            .map(|p: &Point2| (p.x, p.y))
            .collect();
        corners.push(corners[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(corners, colour.stroke_width(2))))
            .map_err(|e| fail(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{}", o.id),
                (o.center.x, o.center.y),
                ("sans-serif", 16).into_font().color(&colour),
            )))
            .map_err(|e| fail(e.to_string()))?;
    }
    root.present().map_err(|e| fail(e.to_string()))
}
