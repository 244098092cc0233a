//! The state layout: a list of named blocks (name, offset, size).
//!
//! Layouts let reports speak in state names ("ψ_E", "b_aN") instead of indices, and let an
//! aiding model append its own error states (a Doppler bias, a clock drift) to an INS state
//! without anyone editing offsets by hand.

use crate::{EstimationError, Result};
use std::ops::Range;

/// One named block of consecutive states.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    /// Block name, e.g. `"position"` or `"gyro_bias"`.
    pub name: String,
    /// Index of the block's first state.
    pub offset: usize,
    /// Names of the block's components, e.g. `["δr_E", "δr_N", "δr_U"]`; its length is
    /// the block size.
    pub components: Vec<String>,
}

impl Block {
    /// Number of states in the block.
    pub fn size(&self) -> usize {
        self.components.len()
    }

    /// The state indices of the block.
    pub fn range(&self) -> Range<usize> {
        self.offset..self.offset + self.size()
    }
}

/// An ordered list of named blocks covering the state vector without gaps.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct StateLayout {
    blocks: Vec<Block>,
}

impl StateLayout {
    /// An empty layout.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a block with the given component names and returns its index range.
    ///
    /// Fails with [`EstimationError::DuplicateBlock`] if the name is taken, and with
    /// [`EstimationError::InvalidParameter`] if `components` is empty.
    pub fn push<S: AsRef<str>>(&mut self, name: &str, components: &[S]) -> Result<Range<usize>> {
        if self.blocks.iter().any(|b| b.name == name) {
            return Err(EstimationError::DuplicateBlock {
                name: name.to_string(),
            });
        }
        if components.is_empty() {
            return Err(EstimationError::InvalidParameter {
                what: "state block",
                reason: "a block needs at least one component",
            });
        }
        let block = Block {
            name: name.to_string(),
            offset: self.dim(),
            components: components.iter().map(|c| c.as_ref().to_string()).collect(),
        };
        let range = block.range();
        self.blocks.push(block);
        Ok(range)
    }

    /// Builder form of [`push`](Self::push).
    pub fn with<S: AsRef<str>>(mut self, name: &str, components: &[S]) -> Result<Self> {
        self.push(name, components)?;
        Ok(self)
    }

    /// Appends every block of `other` after the blocks of `self`.
    pub fn append(&mut self, other: &StateLayout) -> Result<()> {
        for b in &other.blocks {
            self.push(&b.name, &b.components)?;
        }
        Ok(())
    }

    /// Total number of states.
    pub fn dim(&self) -> usize {
        self.blocks.last().map_or(0, |b| b.offset + b.size())
    }

    /// The blocks in order.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// The block with the given name.
    pub fn block(&self, name: &str) -> Result<&Block> {
        self.blocks
            .iter()
            .find(|b| b.name == name)
            .ok_or_else(|| EstimationError::UnknownBlock {
                name: name.to_string(),
            })
    }

    /// The index range of the named block.
    pub fn range(&self, name: &str) -> Result<Range<usize>> {
        self.block(name).map(Block::range)
    }

    /// The name of state `index` (its component name), if it exists.
    pub fn state_name(&self, index: usize) -> Option<&str> {
        self.blocks
            .iter()
            .find(|b| b.range().contains(&index))
            .map(|b| b.components[index - b.offset].as_str())
    }

    /// All state names in order.
    pub fn state_names(&self) -> Vec<&str> {
        self.blocks
            .iter()
            .flat_map(|b| b.components.iter().map(String::as_str))
            .collect()
    }

    /// A layout of `n` states named `x1 … xn` in one block `"x"`.
    pub fn numbered(n: usize) -> Self {
        let names: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let mut l = Self::new();
        if n > 0 {
            // cannot fail: fresh layout, non-empty components
            let _ = l.push("x", &names);
        }
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_contiguous_and_named() {
        let mut l = StateLayout::new();
        assert_eq!(l.push("position", &["δr_E", "δr_N", "δr_U"]).unwrap(), 0..3);
        assert_eq!(l.push("velocity", &["δv_E", "δv_N", "δv_U"]).unwrap(), 3..6);
        let mut aid = StateLayout::new();
        aid.push("doppler_bias", &["b_D"]).unwrap();
        l.append(&aid).unwrap();
        assert_eq!(l.dim(), 7);
        assert_eq!(l.state_name(6), Some("b_D"));
        assert_eq!(l.range("velocity").unwrap(), 3..6);
        assert!(matches!(
            l.push("velocity", &["a"]),
            Err(EstimationError::DuplicateBlock { .. })
        ));
        assert!(matches!(
            l.block("nope"),
            Err(EstimationError::UnknownBlock { .. })
        ));
        assert_eq!(StateLayout::numbered(2).state_names(), vec!["x1", "x2"]);
    }
}
