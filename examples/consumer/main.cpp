// fss_consumer SCENE.toml OUT.png: renders a scene offscreen (headless EGL) with fss's core
// alone and writes the composite. Exit codes as fss's: 0 done, 2 bad input, 1 failure.
#include <exception>
#include <iostream>

#include <fss/context.h>
#include <fss/error.h>
#include <fss/image.h>
#include <fss/renderer.h>
#include <fss/scene.h>
#include <fss/version.h>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fss_consumer SCENE.toml OUT.png (fss " FSS_VERSION_STRING ")\n";
    return 2;
  }
  try {
    const fss::Scene scene = fss::load_scene(argv[1]);
    fss::HeadlessContext context;  // or any current OpenGL 4.5 core context of your own
    fss::Renderer renderer(scene);
    const fss::Frame frame = renderer.render();
    fss::write_png(argv[2], frame.width, frame.height, 3, frame.composite.data());
    std::cout << argv[2] << " (" << frame.width << "x" << frame.height << ", "
              << renderer.stats().technique << ", " << renderer.stats().parts << " parts)\n";
    return 0;
  } catch (const fss::InputError& e) {
    std::cerr << "fss_consumer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fss_consumer: " << e.what() << "\n";
    return 1;
  }
}
