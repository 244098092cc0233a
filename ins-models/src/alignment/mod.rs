//! Alignment (placeholder).
