# Contact response for posed frames (issue 18): the body's own parts pushed
# to a shared contact surface, the garment pushed out of the body, each
# proven by the exact tests below it.
tryon_module(NAME contact
  SOURCES
    src/displacement_field.cpp
    src/body_contact.cpp
    src/garment_response.cpp
  PUBLIC_DEPS tryon::core tryon::validate tryon::verify
  PRIVATE_DEPS tryon::rig TBB::tbb)
