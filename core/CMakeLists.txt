celestim_add_library(
  NAME core
  SRCS camera_model.cpp
       config_io.cpp
       spectral.cpp
       star_catalog.cpp
       corto_import.cpp
       default_scene.cpp
       errors.cpp
       image_io.cpp
       json_reader.cpp
       label_catalog.cpp
       mesh.cpp
       gltf_io.cpp
       mesh_io.cpp
       model_config.cpp
       model_generator.cpp
       optics.cpp
       model_io.cpp
       procedural_body.cpp
       record_json.cpp
       progress.cpp
       reflectance_catalog.cpp
       render_job.cpp
       sample_layout.cpp
  PUBLIC_LINK_LIBS Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS opencv_imgcodecs opencv_imgproc tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF)
