//! Decoding a raw cloud (the PointCloud2 layout) into camera-frame points, checking every
//! size and offset so that bad input is an error, never a panic.

use std::borrow::Cow;

use super::error::PerceptionError;
use super::passes::PER_TASK;
use super::raw::{RawCloud, RawField, datatype};
use crate::math::Point3;
use crate::parallel::{concat, pieces_mut};

/// Points in the camera frame, one per pixel for an organized cloud; invalid ones NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraCloud {
    /// Points per row.
    pub width: usize,
    /// Rows (1 when unorganized).
    pub height: usize,
    /// `width * height` points, row-major; NaN where the sensor saw nothing.
    pub points: Vec<Point3>,
    /// Colour per point when the cloud has `rgb` or `rgba`.
    pub colours: Option<Vec<[u8; 3]>>,
    /// Points that are finite.
    pub valid: usize,
}

impl CameraCloud {
    /// Whether the points keep the camera's pixel grid.
    pub fn is_organized(&self) -> bool {
        self.height > 1
    }

    /// Points in the cloud.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Every `stride`-th pixel of every `stride`-th row, the first of each kept (an
    /// organized cloud of `ceil(width / stride)` x `ceil(height / stride)` points whose
    /// pixel `(u, v)` is this one's `(stride u, stride v)`); an unorganized cloud, or a
    /// stride of 1, is borrowed as it is.
    pub fn strided(&self, stride: usize) -> Cow<'_, CameraCloud> {
        if !self.is_organized() || stride <= 1 {
            return Cow::Borrowed(self);
        }
        let width = self.width.div_ceil(stride);
        let height = self.height.div_ceil(stride);
        let points = strided(&self.points, self.width, stride);
        let colours = self.colours.as_deref().map(|c| strided(c, self.width, stride));
        let valid = points.iter().filter(|p| p.x.is_finite()).count();
        Cow::Owned(CameraCloud {
            width,
            height,
            points,
            colours,
            valid,
        })
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// Every `stride`-th item of every `stride`-th row of `width` items.
fn strided<T: Copy>(all: &[T], width: usize, stride: usize) -> Vec<T> {
    all.chunks(width)
        .step_by(stride)
        .flat_map(|row| row.iter().step_by(stride).copied())
        .collect()
}

fn malformed(message: impl Into<String>) -> PerceptionError {
    PerceptionError::MalformedCloud(message.into())
}

/// Reads one float field of every point.
#[derive(Debug, Clone, Copy)]
struct FloatField {
    offset: usize,
    wide: bool,
}

impl FloatField {
    fn new(cloud: &RawCloud<'_>, name: &'static str) -> Result<Self, PerceptionError> {
        let field = cloud.field(name).ok_or(PerceptionError::BadField {
            field: name,
            problem: "missing".into(),
        })?;
        let wide = match field.datatype {
            datatype::FLOAT32 => false,
            datatype::FLOAT64 => true,
            other => {
                return Err(PerceptionError::BadField {
                    field: name,
                    problem: format!("datatype {other} is not float32 or float64"),
                });
            }
        };
        check_fits(cloud, field, if wide { 8 } else { 4 })?;
        Ok(Self {
            offset: field.offset as usize,
            wide,
        })
    }

    fn read(&self, point: &[u8], big_endian: bool) -> f32 {
        let o = self.offset;
        if self.wide {
            let b: [u8; 8] = [
                point[o],
                point[o + 1],
                point[o + 2],
                point[o + 3],
                point[o + 4],
                point[o + 5],
                point[o + 6],
                point[o + 7],
            ];
            (if big_endian {
                f64::from_be_bytes(b)
            } else {
                f64::from_le_bytes(b)
            }) as f32
        } else {
            let b = [point[o], point[o + 1], point[o + 2], point[o + 3]];
            if big_endian {
                f32::from_be_bytes(b)
            } else {
                f32::from_le_bytes(b)
            }
        }
    }
}

/// Where a point's fields are in a cloud's bytes, and how its rows are laid out.
#[derive(Debug, Clone, Copy)]
struct Layout {
    /// Little-endian float32 coordinates.
    fast: bool,
    big: bool,
    x: FloatField,
    y: FloatField,
    z: FloatField,
    /// The packed colour's offset.
    colour: Option<usize>,
    width: usize,
    step: usize,
    row_step: usize,
    /// Every `stride`-th point of every `stride`-th row is decoded.
    stride: usize,
}

impl Layout {
    /// The points of the decoded rows from `first` on (the cloud's rows `stride` times
    /// those), written into `points` (NaN left where one is not finite), and their colours
    /// pushed onto `colours`: how many are finite, and the colours.
    fn decode_rows(
        self,
        data: &[u8],
        first: usize,
        points: &mut [Point3],
        mut colours: Option<Vec<[u8; 3]>>,
    ) -> (usize, Option<Vec<[u8; 3]>>) {
        let Self {
            width,
            step,
            row_step,
            stride,
            ..
        } = self;
        let mut valid = 0;
        let step = step.max(1);
        for (k, out) in points.chunks_mut(width.div_ceil(stride).max(1)).enumerate() {
            let start = (first + k) * stride * row_step;
            let Some(bytes) = data.get(start..start + width * step) else {
                continue; // not reached: the data's length is checked before
            };
            // Every point of the row in its own loop: a step of one would cost the
            // strided loop's count an item.
            let row = bytes.chunks_exact(step);
            valid += if stride == 1 {
                self.decode_row(row, out, colours.as_mut())
            } else {
                self.decode_row(row.step_by(stride), out, colours.as_mut())
            };
        }
        (valid, colours)
    }

    /// One row's `points` (each a point's bytes) into `out`, and their colours pushed onto
    /// `colours`: how many are finite.
    fn decode_row<'b>(
        &self,
        points: impl ExactSizeIterator<Item = &'b [u8]> + Clone,
        out: &mut [Point3],
        colours: Option<&mut Vec<[u8; 3]>>,
    ) -> usize {
        let Self {
            fast, big, x, y, z, ..
        } = *self;
        let mut valid = 0;
        for (point, out) in points.clone().zip(out.iter_mut()) {
            let p = if fast {
                let f = |o: usize| {
                    let bytes: [u8; 4] = point[o..o + 4].try_into().unwrap_or([0xFF; 4]);
                    f32::from_le_bytes(bytes)
                };
                Point3::new(f(x.offset), f(y.offset), f(z.offset))
            } else {
                Point3::new(x.read(point, big), y.read(point, big), z.read(point, big))
            };
            if p.x.is_finite() && p.y.is_finite() && p.z.is_finite() {
                valid += 1;
                *out = p;
            }
        }
        // The row's colours in a second pass over its bytes (still in cache): a list
        // extended from an iterator of known length is written without a check an item,
        // where pushing checked each. The packed colour is 0x00RRGGBB: its red, green and
        // blue bytes are picked where the byte order puts them, without making the word.
        if let (Some(o), Some(colours)) = (self.colour, colours) {
            let field = |point: &[u8]| match point.get(o..o + 4) {
                Some(&[b0, b1, b2, b3]) => [b0, b1, b2, b3],
                _ => [0; 4],
            };
            if big {
                colours.extend(points.map(|point| {
                    let [_, r, g, b] = field(point);
                    [r, g, b]
                }));
            } else {
                colours.extend(points.map(|point| {
                    let [b, g, r, _] = field(point);
                    [r, g, b]
                }));
            }
        }
        valid
    }
}

fn check_fits(cloud: &RawCloud<'_>, field: &RawField<'_>, size: u32) -> Result<(), PerceptionError> {
    if u64::from(field.offset) + u64::from(size) > u64::from(cloud.point_step) {
        return Err(malformed(format!(
            "field `{}` at offset {} does not fit in a point of {} bytes",
            field.name, field.offset, cloud.point_step
        )));
    }
    Ok(())
}

/// Decodes `cloud`, refusing more than `max_points` points.
pub fn decode<'a>(cloud: impl Into<RawCloud<'a>>, max_points: usize) -> Result<CameraCloud, PerceptionError> {
    decode_strided(cloud, max_points, 1)
}

/// Decodes every `stride`-th point of every `stride`-th row of an organized `cloud` (as
/// [`CameraCloud::strided`] of the whole cloud would keep them); an unorganized cloud
/// whole. Every size is checked as [`decode`] checks it, and more than `max_points` points
/// in the whole cloud are refused.
pub fn decode_strided<'a>(
    cloud: impl Into<RawCloud<'a>>,
    max_points: usize,
    stride: usize,
) -> Result<CameraCloud, PerceptionError> {
    let cloud = &cloud.into();
    let (width, height) = (cloud.width as usize, cloud.height as usize);
    let total = width
        .checked_mul(height)
        .ok_or_else(|| malformed("width x height overflows"))?;
    if total > max_points {
        return Err(PerceptionError::TooManyPoints {
            points: total,
            cap: max_points,
        });
    }
    let step = cloud.point_step as usize;
    if step == 0 && total > 0 {
        return Err(malformed("point_step is 0"));
    }
    if (cloud.row_step as usize) < width * step {
        return Err(malformed(format!(
            "row_step {} is shorter than width {width} x point_step {step}",
            cloud.row_step
        )));
    }
    let needed = cloud.row_step as usize * height;
    if cloud.data.len() < needed {
        return Err(malformed(format!(
            "data holds {} bytes, row_step x height needs {needed}",
            cloud.data.len()
        )));
    }
    let (x, y, z) = (
        FloatField::new(cloud, "x")?,
        FloatField::new(cloud, "y")?,
        FloatField::new(cloud, "z")?,
    );
    let colour = ["rgb", "rgba"]
        .iter()
        .filter_map(|n| cloud.field(n))
        .find(|f| matches!(f.datatype, datatype::FLOAT32 | datatype::UINT32 | datatype::INT32))
        .map(|f| check_fits(cloud, f, 4).map(|()| f.offset as usize))
        .transpose()?;

    let big = cloud.is_bigendian;
    let layout = Layout {
        fast: !big && !x.wide && !y.wide && !z.wide,
        big,
        x,
        y,
        z,
        colour,
        width,
        step,
        row_step: cloud.row_step as usize,
        stride: if height > 1 { stride.max(1) } else { 1 },
    };
    let (width, height) = (width.div_ceil(layout.stride), height.div_ceil(layout.stride));
    let nan = Point3::new(f32::NAN, f32::NAN, f32::NAN);
    let mut points = vec![nan; width * height];
    // Pushed, never allocated zeroed: jemalloc (`rummaged`'s allocator) makes a large
    // zeroed block by handing a reused one's pages back to the kernel, so that each page
    // faults again when written. Pieces of whole rows, each writing its points in place;
    // their colours joined in order.
    let rows_per_task = (PER_TASK / width.max(1)).max(1);
    let pieces = pieces_mut(&mut points, rows_per_task * width, |start, points| {
        let piece_colours = colour.map(|_| Vec::with_capacity(points.len()));
        layout.decode_rows(cloud.data, start / width.max(1), points, piece_colours)
    });
    let valid: usize = pieces.iter().map(|(n, _)| n).sum();
    let colours = pieces
        .into_iter()
        .map(|(_, piece_colours)| piece_colours)
        .collect::<Option<Vec<_>>>()
        .map(concat);
    if valid == 0 {
        return Err(PerceptionError::NoValidPoints { total });
    }
    Ok(CameraCloud {
        width,
        height,
        points,
        colours,
        valid,
    })
}
