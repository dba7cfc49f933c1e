//! OBJ + MTL loading.
