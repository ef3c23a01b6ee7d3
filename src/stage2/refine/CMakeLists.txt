# stage2/refine: the trained refiner in the program: its interface, presets, the model folder's
# refiner.json and the pipeline stage (plain C++; the models come from libmatchloc_learned.so).
matchloc_library(matchloc_stage2_refine
  SOURCES presets.cc refiner_model.cc refiner_stage.cc refiner_library.cc
  DEPS matchloc_stage2_inputs matchloc_pipeline matchloc_matchers nlohmann_json::nlohmann_json)
