colonsim_add_module(common SOURCES config.cc csv.cc fs.cc progress.cc sampling.cc thread_pool.cc
                    DEPS yaml-cpp Eigen3::Eigen Threads::Threads)
