#include "intentsim/render/video.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace intentsim::render {
namespace {

constexpr int kMaxVideoSide = 8192;
constexpr size_t kQueuedFrames = 2;

std::string AvError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof(text));
  return text;
}

// The first encoder of `names` that this FFmpeg has.
const AVCodec* FindEncoder(std::initializer_list<const char*> names) {
  for (const char* name : names) {
    if (const AVCodec* c = avcodec_find_encoder_by_name(name)) return c;
  }
  return nullptr;
}

}  // namespace

std::string VideoContainer(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".mp4") return "mp4";
  if (ext == ".webm") return "webm";
  throw std::invalid_argument("video file '" + path + "' has the extension '" + ext +
                              "'; hint: .mp4 (H.264) or .webm (VP9)");
}

void VideoOptions::Validate() const {
  if (container != "mp4" && container != "webm") {
    throw std::invalid_argument("VideoOptions::container = '" + container +
                                "'. Violated constraint: mp4 or webm");
  }
  if (fps < 1 || fps > 240) {
    throw std::invalid_argument("VideoOptions::fps = " + std::to_string(fps) +
                                ". Violated constraint: 1 <= fps <= 240");
  }
  if (crf < 0 || crf > 51) {
    throw std::invalid_argument("VideoOptions::crf = " + std::to_string(crf) +
                                ". Violated constraint: 0 <= crf <= 51");
  }
}

struct VideoWriter::Impl {
  std::string path;
  int width = 0, height = 0;
  std::string codec_name;
  AVFormatContext* format = nullptr;
  AVCodecContext* encoder = nullptr;
  AVStream* stream = nullptr;
  AVFrame* yuv = nullptr;
  AVFrame* rgb = nullptr;  // the input, padded as swscale's vector code reads past row ends
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  int64_t next_pts = 0;
  int added = 0;

  // The queue between the caller and the encoding thread.
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Image> queue;
  bool closing = false;
  std::exception_ptr error;
  std::thread worker;

  ~Impl() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&yuv);
    av_frame_free(&rgb);
    avcodec_free_context(&encoder);
    if (format != nullptr) {
      if (format->pb != nullptr) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  [[noreturn]] void Fail(const std::string& what, int code) const {
    throw std::runtime_error("video '" + path + "': " + what + " (" + AvError(code) + ")");
  }

  void Open(const VideoOptions& o) {
    av_log_set_level(AV_LOG_ERROR);  // FFmpeg's own messages: errors only
    int rc = avformat_alloc_output_context2(&format, nullptr, o.container.c_str(), path.c_str());
    if (rc < 0 || format == nullptr) Fail("cannot set up the " + o.container + " container", rc);
    format->flags |= AVFMT_FLAG_BITEXACT;
    const AVCodec* codec = o.container == "mp4" ? FindEncoder({"libx264", "mpeg4"})
                                                : FindEncoder({"libvpx-vp9", "libvpx"});
    if (codec == nullptr) {
      throw std::runtime_error("video '" + path + "': this FFmpeg has no encoder for " +
                               o.container +
                               "; hint: install libavcodec59 with libx264 or "
                               "libvpx (Debian's libavcodec-extra)");
    }
    codec_name = codec->name;
    stream = avformat_new_stream(format, nullptr);
    encoder = avcodec_alloc_context3(codec);
    if (stream == nullptr || encoder == nullptr) Fail("out of memory", AVERROR(ENOMEM));
    encoder->width = width;
    encoder->height = height;
    encoder->time_base = AVRational{1, o.fps};
    encoder->framerate = AVRational{o.fps, 1};
    encoder->pix_fmt = AV_PIX_FMT_YUV420P;
    encoder->gop_size = 2 * o.fps;
    encoder->thread_count = 1;  // one encoding thread: bit-exact, and the caller draws meanwhile
    encoder->flags |= AV_CODEC_FLAG_BITEXACT;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) encoder->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    const std::string crf = std::to_string(o.crf);
    if (codec_name == "libx264") {
      av_opt_set(encoder->priv_data, "preset", "veryfast", 0);
      av_opt_set(encoder->priv_data, "crf", crf.c_str(), 0);
      // Without macroblock-tree rate control: with it, the same frames gave another file in
      // about one run of ten (from the frames flushed at the end of the stream on), single
      // threaded as well; without it 40 runs of 40 were the same bytes.
      av_opt_set(encoder->priv_data, "x264-params", "mbtree=0", 0);
    } else if (codec_name == "libvpx-vp9" || codec_name == "libvpx") {
      encoder->bit_rate = 0;
      av_opt_set(encoder->priv_data, "crf", std::to_string(o.crf * 63 / 51).c_str(), 0);
      av_opt_set(encoder->priv_data, "deadline", "realtime", 0);
      av_opt_set(encoder->priv_data, "cpu-used", "8", 0);
    } else {
      encoder->flags |= AV_CODEC_FLAG_QSCALE;
      encoder->global_quality = FF_QP2LAMBDA * std::clamp(o.crf / 6 + 1, 2, 31);
    }
    if ((rc = avcodec_open2(encoder, codec, nullptr)) < 0) Fail("cannot open " + codec_name, rc);
    if ((rc = avcodec_parameters_from_context(stream->codecpar, encoder)) < 0) {
      Fail("cannot describe the stream", rc);
    }
    stream->time_base = encoder->time_base;
    if ((rc = avio_open(&format->pb, path.c_str(), AVIO_FLAG_WRITE)) < 0) {
      Fail("cannot open the file for writing", rc);
    }
    if ((rc = avformat_write_header(format, nullptr)) < 0) Fail("cannot write the header", rc);
    yuv = av_frame_alloc();
    rgb = av_frame_alloc();
    packet = av_packet_alloc();
    if (yuv == nullptr || rgb == nullptr || packet == nullptr) {
      Fail("out of memory", AVERROR(ENOMEM));
    }
    yuv->format = encoder->pix_fmt;
    yuv->width = width;
    yuv->height = height;
    if ((rc = av_frame_get_buffer(yuv, 0)) < 0) Fail("cannot allocate a frame", rc);
    rgb->format = AV_PIX_FMT_RGB24;
    rgb->width = width;
    rgb->height = height;
    if ((rc = av_frame_get_buffer(rgb, 0)) < 0) Fail("cannot allocate a frame", rc);
    sws = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BILINEAR | SWS_ACCURATE_RND | SWS_BITEXACT, nullptr, nullptr, nullptr);
    if (sws == nullptr) Fail("cannot set up the colour conversion", AVERROR(EINVAL));
  }

  // Sends `frame` (nullptr: the end) and writes every packet the encoder has ready.
  void Encode(const AVFrame* frame) {
    int rc = avcodec_send_frame(encoder, frame);
    if (rc < 0) Fail("cannot encode frame " + std::to_string(next_pts), rc);
    for (;;) {
      rc = avcodec_receive_packet(encoder, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) Fail("cannot encode frame " + std::to_string(next_pts), rc);
      av_packet_rescale_ts(packet, encoder->time_base, stream->time_base);
      packet->stream_index = stream->index;
      rc = av_interleaved_write_frame(format, packet);
      if (rc < 0) Fail("cannot write (disk full?)", rc);
    }
  }

  void EncodeImage(const Image& image) {
    int rc = av_frame_make_writable(yuv);
    if (rc < 0) Fail("cannot reuse the frame buffer", rc);
    for (int y = 0; y < height; ++y) {
      std::memcpy(rgb->data[0] + static_cast<ptrdiff_t>(y) * rgb->linesize[0],
                  image.rgb.data() + static_cast<size_t>(3 * width) * y,
                  static_cast<size_t>(3 * width));
    }
    sws_scale(sws, rgb->data, rgb->linesize, 0, height, yuv->data, yuv->linesize);
    yuv->pts = next_pts++;
    Encode(yuv);
  }

  void Run() {
    try {
      for (;;) {
        Image image;
        {
          std::unique_lock<std::mutex> lock(mutex);
          changed.wait(lock, [&] { return !queue.empty() || closing; });
          if (queue.empty()) return;
          image = std::move(queue.front());
          queue.pop_front();
        }
        changed.notify_all();
        EncodeImage(image);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      error = std::current_exception();
      queue.clear();
      closing = true;
      changed.notify_all();
    }
  }

  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      closing = true;
    }
    changed.notify_all();
    if (worker.joinable()) worker.join();
  }
};

VideoWriter::VideoWriter(const std::string& path, int width_px, int height_px,
                         const VideoOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  if (width_px < 2 || height_px < 2 || width_px > kMaxVideoSide || height_px > kMaxVideoSide ||
      width_px % 2 != 0 || height_px % 2 != 0) {
    throw std::invalid_argument("video '" + path + "': size " + std::to_string(width_px) + "x" +
                                std::to_string(height_px) +
                                " is not even on both sides within 2-8192 pixels; hint: e.g. "
                                "640x480 (the codecs halve the colour resolution)");
  }
  impl_->path = path;
  impl_->width = width_px;
  impl_->height = height_px;
  impl_->Open(options);
  impl_->worker = std::thread([this] { impl_->Run(); });
}

VideoWriter::~VideoWriter() { impl_->Stop(); }

void VideoWriter::Add(Image frame) {
  if (frame.width_px != impl_->width || frame.height_px != impl_->height ||
      frame.rgb.size() != static_cast<size_t>(3 * impl_->width * impl_->height)) {
    throw std::invalid_argument(
        "video '" + impl_->path + "': frame " + std::to_string(impl_->added) + " is " +
        std::to_string(frame.width_px) + "x" + std::to_string(frame.height_px) + ", not " +
        std::to_string(impl_->width) + "x" + std::to_string(impl_->height));
  }
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->changed.wait(lock, [&] { return impl_->queue.size() < kQueuedFrames || impl_->closing; });
  if (impl_->error) std::rethrow_exception(impl_->error);
  if (impl_->closing) throw std::logic_error("VideoWriter::Add after Finish");
  impl_->queue.push_back(std::move(frame));
  ++impl_->added;
  lock.unlock();
  impl_->changed.notify_all();
}

void VideoWriter::Finish() {
  impl_->Stop();
  if (impl_->error) std::rethrow_exception(impl_->error);
  impl_->Encode(nullptr);
  const int rc = av_write_trailer(impl_->format);
  if (rc < 0) impl_->Fail("cannot write the trailer (disk full?)", rc);
  if (avio_closep(&impl_->format->pb) < 0) impl_->Fail("cannot close the file", AVERROR(EIO));
}

const std::string& VideoWriter::codec() const { return impl_->codec_name; }

int VideoWriter::frames_added() const { return impl_->added; }

}  // namespace intentsim::render
