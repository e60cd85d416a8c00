//! The augmented Reeb graph of a scalar field on a manifold mesh.
