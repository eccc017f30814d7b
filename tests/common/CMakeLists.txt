burrow_add_test(yaml_reader_test SOURCES yaml_reader_test.cc LIBS burrow_common)
burrow_add_test(seqlock_test SOURCES seqlock_test.cc LIBS burrow_common)
burrow_add_test(robot_model_test SOURCES robot_model_test.cc LIBS burrow_common)
burrow_add_test(spsc_ring_test SOURCES spsc_ring_test.cc LIBS burrow_common)
