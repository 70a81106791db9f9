//! Per-point and per-cell data carried alongside a mesh: the normals, colours
//! or intensities a point file held, and the quality measures of each
//! tetrahedron. Readers fill point fields; mesh writers that support them
//! write point and cell fields.

/// A named array of `components` numbers per item (per point or per cell),
/// stored item-major: item `i` is `values[i * components..(i + 1) * components]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The name, as the file called it (`"normals"`, `"rgb"`, `"intensity"`, ...).
    pub name: String,
    /// Numbers per item (1 for a scalar, 3 for a normal or a colour).
    pub components: usize,
    /// The numbers, `components` per item.
    pub values: Vec<f64>,
}

impl Field {
    /// A field of `components` numbers per item; `values.len()` must be a multiple.
    pub fn new(name: impl Into<String>, components: usize, values: Vec<f64>) -> Field {
        debug_assert!(components > 0 && values.len() % components == 0);
        Field {
            name: name.into(),
            components,
            values,
        }
    }

    /// How many items (points or cells) the field describes.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.components).unwrap_or(0)
    }

    /// Whether the field describes no item.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
