# signmap-train-vocab: trains a bag-of-words vocabulary (libs/bow) from the ORB
# features of images (a folder, a TUM rgb.txt, or simulator frames), or
# converts a DBoW3 vocabulary into the project's binary format.
signmap_cc_binary(
  NAME train_vocab
  OUTPUT_NAME signmap-train-vocab
  SRCS main.cc
  DEPS signmap::bow signmap::bow_sim signmap::vision signmap::datasets signmap::sim signmap::common
       absl::strings opencv_imgcodecs
)
