# Rigging (issue 7): skeleton embedding, bone-heat skin weights, skinning.
tryon_module(NAME rig
  SOURCES
    src/embed_skeleton.cpp
    src/body_frame.cpp
    src/distance_field.cpp
    src/medial_graph.cpp
    src/discrete_embedding.cpp
    src/refine_embedding.cpp
    src/skin_weights.cpp
    src/skin_weights_io.cpp
    src/bone_heat.cpp
    src/skinning.cpp
    src/avatar_rig.cpp
  PUBLIC_DEPS tryon::core tryon::io tryon::motion Eigen3::Eigen
  PRIVATE_DEPS tryon::validate TBB::tbb)
