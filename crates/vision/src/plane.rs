//! [`Plane`]: one value per pixel, row-major — the picture type of every step after decoding.
//!
//! One small type rather than `image`'s buffers: the pipeline holds planes of bytes, counts,
//! labels, `f32` strengths and flags, which `image::ImageBuffer` (pixels of primitive channels
//! only, no row slices) does not all hold; a plane of bytes becomes a [`GrayImage`] without
//! copying where `imageproc` or the public API needs one.

use image::GrayImage;
use std::ops::{Index, IndexMut};

/// A `width × height` picture of `T`, row-major.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub(crate) struct Plane<T> {
    width: usize,
    height: usize,
    data: Vec<T>,
}

impl<T: Copy> Plane<T> {
    /// A plane with every pixel `fill`.
    pub fn new(width: usize, height: usize, fill: T) -> Plane<T> {
        Plane {
            width,
            height,
            data: vec![fill; width * height],
        }
    }

    /// A plane made of `data`, row after row.
    ///
    /// # Panics
    /// When `data` does not hold `width × height` values.
    pub fn from_vec(width: usize, height: usize, data: Vec<T>) -> Plane<T> {
        assert_eq!(data.len(), width * height, "a {width} × {height} plane");
        Plane {
            width,
            height,
            data,
        }
    }

    /// A plane whose pixel `(x, y)` is `f(x, y)`, in raster order.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> T) -> Plane<T> {
        let data = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Plane {
            width,
            height,
            data,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// `(width, height)`.
    pub fn dimensions(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The pixels, row after row.
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }

    /// The pixels, row after row, to change.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    /// The pixels, row after row, as a vector.
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }

    /// Row `y`.
    pub fn row(&self, y: usize) -> &[T] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Row `y`, to change.
    pub fn row_mut(&mut self, y: usize) -> &mut [T] {
        &mut self.data[y * self.width..(y + 1) * self.width]
    }

    /// The rows, top to bottom (none when the plane is empty).
    pub fn rows(&self) -> std::slice::ChunksExact<'_, T> {
        self.data.chunks_exact(self.width.max(1))
    }

    /// The rows, top to bottom, to change.
    pub fn rows_mut(&mut self) -> std::slice::ChunksExactMut<'_, T> {
        self.data.chunks_exact_mut(self.width.max(1))
    }

    /// The plane of `f` of each pixel.
    pub fn map<U: Copy>(&self, f: impl FnMut(&T) -> U) -> Plane<U> {
        Plane {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(f).collect(),
        }
    }

    /// The box `(x0, y0, x1, y1)` (ends excluded) around the pixels where `set` holds; `None`
    /// when there are none.
    pub fn bounds(&self, set: impl Fn(&T) -> bool) -> Option<(usize, usize, usize, usize)> {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for (y, row) in self.rows().enumerate() {
            for (x, v) in row.iter().enumerate() {
                if set(v) {
                    x0 = x0.min(x);
                    y0 = y0.min(y);
                    x1 = x1.max(x + 1);
                    y1 = y1.max(y + 1);
                }
            }
        }
        (x0 != usize::MAX).then_some((x0, y0, x1, y1))
    }

    /// The `width × height` part of the plane whose top-left pixel is `(x0, y0)`.
    pub fn crop(&self, x0: usize, y0: usize, width: usize, height: usize) -> Plane<T> {
        let mut data = Vec::with_capacity(width * height);
        for y in y0..y0 + height {
            data.extend_from_slice(&self.row(y)[x0..x0 + width]);
        }
        Plane::from_vec(width, height, data)
    }
}

impl Plane<u8> {
    /// The plane as a grey image (no copy).
    pub fn into_gray(self) -> GrayImage {
        GrayImage::from_raw(self.width as u32, self.height as u32, self.data)
            .expect("a plane holds width × height bytes")
    }

    /// The number of non-zero pixels.
    pub fn count_set(&self) -> usize {
        self.data.iter().filter(|&&v| v != 0).count()
    }
}

impl<T> Index<(usize, usize)> for Plane<T> {
    type Output = T;

    /// The pixel at `(x, y)`.
    fn index(&self, (x, y): (usize, usize)) -> &T {
        debug_assert!(x < self.width, "x {x} in a plane {} wide", self.width);
        &self.data[y * self.width + x]
    }
}

impl<T> IndexMut<(usize, usize)> for Plane<T> {
    fn index_mut(&mut self, (x, y): (usize, usize)) -> &mut T {
        debug_assert!(x < self.width, "x {x} in a plane {} wide", self.width);
        &mut self.data[y * self.width + x]
    }
}

#[cfg(test)]
mod tests {
    use super::Plane;

    #[test]
    fn rows_pixels_and_crops_agree() {
        let p = Plane::from_fn(4, 3, |x, y| (10 * y + x) as u8);
        assert_eq!(p.row(2), &[20, 21, 22, 23]);
        assert_eq!(p[(1, 2)], 21);
        assert_eq!(p.rows().count(), 3);
        let c = p.crop(1, 1, 2, 2);
        assert_eq!(c.as_slice(), &[11, 12, 21, 22]);
        let g = p.clone().into_gray();
        assert_eq!(g.get_pixel(3, 1).0[0], 13);
        assert_eq!(g.into_raw(), p.as_slice());
        assert_eq!(Plane::new(0, 5, 0u8).rows().count(), 0);
        assert_eq!(p.bounds(|&v| v % 10 == 2 && v > 10), Some((2, 1, 3, 3)));
        assert_eq!(p.bounds(|&v| v > 100), None);
    }
}
