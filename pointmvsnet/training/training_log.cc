// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/training_log.h"

#include "colmap_plugin/formats/workspace.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mvs {
namespace {

constexpr const char* kHeader =
    "phase,step,epoch,hours,learning_rate,seconds_per_step,loss,loss_coarse,loss_flow1,loss_flow2,loss_flow3,"
    "range_error,within_0.5pct,within_1pct,within_2pct";
// Logs written before the third flow iteration was trained: no loss_flow3 column (read as NaN).
constexpr const char* kHeaderTwoFlows =
    "phase,step,epoch,hours,learning_rate,seconds_per_step,loss,loss_coarse,loss_flow1,loss_flow2,range_error,"
    "within_0.5pct,within_1pct,within_2pct";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Number(double value) {
  if (std::isnan(value)) return "nan";
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

double ParseNumber(const std::string& text) {
  if (text == "nan" || text.empty()) return kNaN;
  size_t used = 0;
  const double value = std::stod(text, &used);
  if (used != text.size()) throw std::invalid_argument(text);
  return value;
}

// Data range -> pixel mapping of one panel.
struct Panel {
  cv::Rect area;
  double x0, x1, y0, y1;
  cv::Point At(double x, double y) const {
    const double u = (x - x0) / std::max(x1 - x0, 1e-12), v = (y - y0) / std::max(y1 - y0, 1e-12);
    return {area.x + static_cast<int>(std::lround(u * area.width)),
            area.y + area.height - static_cast<int>(std::lround(v * area.height))};
  }
};

void DrawAxes(cv::Mat& image, const Panel& panel, const std::string& title, const std::string& y_label, bool log_y) {
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (int i = 0; i <= 4; ++i) {
    const double y = panel.y0 + (panel.y1 - panel.y0) * i / 4.0;
    const cv::Point left = panel.At(panel.x0, y), right = panel.At(panel.x1, y);
    cv::line(image, left, right, grid, 1);
    char text[32];
    std::snprintf(text, sizeof(text), "%.3g", log_y ? std::pow(10.0, y) : y);
    cv::putText(image, text, left + cv::Point(-58, 4), font, 0.4, black, 1, cv::LINE_AA);
  }
  for (int i = 0; i <= 4; ++i) {
    const double x = panel.x0 + (panel.x1 - panel.x0) * i / 4.0;
    const cv::Point bottom = panel.At(x, panel.y0);
    cv::line(image, bottom, panel.At(x, panel.y1), grid, 1);
    char text[32];
    std::snprintf(text, sizeof(text), "%.0f", x);
    cv::putText(image, text, bottom + cv::Point(-12, 18), font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::rectangle(image, panel.area, black, 1);
  cv::putText(image, title, cv::Point(panel.area.x, panel.area.y - 10), font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(image, y_label, cv::Point(panel.area.x - 58, panel.area.y + panel.area.height + 36), font, 0.4, black, 1,
              cv::LINE_AA);
  cv::putText(image, "step", cv::Point(panel.area.x + panel.area.width - 30, panel.area.y + panel.area.height + 36),
              font, 0.4, black, 1, cv::LINE_AA);
}

// Polyline through the finite points; markers when `markers`.
void DrawSeries(cv::Mat& image, const Panel& panel, const std::vector<std::pair<double, double>>& points,
                const cv::Scalar& colour, int thickness, bool markers) {
  cv::Point previous;
  bool have_previous = false;
  for (const auto& [x, y] : points) {
    if (!std::isfinite(y)) {
      have_previous = false;
      continue;
    }
    const cv::Point p = panel.At(x, std::clamp(y, panel.y0, panel.y1));
    if (have_previous) cv::line(image, previous, p, colour, thickness, cv::LINE_AA);
    if (markers) cv::circle(image, p, 3, colour, cv::FILLED, cv::LINE_AA);
    previous = p;
    have_previous = true;
  }
}

void Legend(cv::Mat& image, const Panel& panel, int line, const std::string& text, const cv::Scalar& colour) {
  const cv::Point at(panel.area.x + 10, panel.area.y + 18 + 16 * line);
  cv::line(image, at + cv::Point(0, -4), at + cv::Point(20, -4), colour, 2, cv::LINE_AA);
  cv::putText(image, text, at + cv::Point(26, 0), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

void AppendTrainingLog(const std::string& path, const TrainingLogRow& row) {
  if (row.phase.empty() || row.phase.find(',') != std::string::npos)
    throw std::invalid_argument(path + ": a training log row needs a phase without commas");
  const bool fresh = !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0;
  if (!fresh) {
    std::ifstream in(path);
    std::string header;
    if (!std::getline(in, header) || header != kHeader)
      throw std::runtime_error(path +
                               ": the training log has another header; rewrite it (resuming does) before "
                               "appending");
  }
  std::ofstream out(path, std::ios::app);
  if (!out) throw std::runtime_error(path + ": cannot open the training log for appending");
  if (fresh) out << kHeader << "\n";
  out << row.phase << "," << row.step << "," << row.epoch << "," << Number(row.hours) << ","
      << Number(row.learning_rate) << "," << Number(row.seconds_per_step) << "," << Number(row.loss) << ","
      << Number(row.loss_coarse) << "," << Number(row.loss_flow1) << "," << Number(row.loss_flow2) << ","
      << Number(row.loss_flow3) << "," << Number(row.range_error) << "," << Number(row.within_0_5) << ","
      << Number(row.within_1) << "," << Number(row.within_2) << "\n";
  out.flush();
  if (!out) throw std::runtime_error(path + ": writing the training log failed");
}

std::vector<TrainingLogRow> ReadTrainingLog(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the training log");
  std::string line;
  if (!std::getline(in, line) || (line != kHeader && line != kHeaderTwoFlows))
    throw std::runtime_error(path + ": not a training log (unexpected header)");
  const bool has_flow3 = line == kHeader;
  const size_t num_fields = has_flow3 ? 15 : 14;
  std::vector<TrainingLogRow> rows;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream split(line);
    std::string field;
    while (std::getline(split, field, ',')) fields.push_back(field);
    if (fields.size() != num_fields)
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected " + std::to_string(num_fields) +
                               " fields, found " + std::to_string(fields.size()));
    try {
      TrainingLogRow row;
      row.phase = fields[0];
      row.step = std::stoll(fields[1]);
      row.epoch = std::stoi(fields[2]);
      std::vector<double*> targets = {&row.hours,       &row.learning_rate, &row.seconds_per_step, &row.loss,
                                      &row.loss_coarse, &row.loss_flow1,    &row.loss_flow2};
      if (has_flow3)
        targets.push_back(&row.loss_flow3);
      else
        row.loss_flow3 = kNaN;
      for (double* target : {&row.range_error, &row.within_0_5, &row.within_1, &row.within_2})
        targets.push_back(target);
      for (size_t i = 0; i < targets.size(); ++i) *targets[i] = ParseNumber(fields[3 + i]);
      rows.push_back(row);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": malformed number in '" + line + "'");
    }
  }
  return rows;
}

void PlotTrainingCurve(const std::vector<TrainingLogRow>& rows, const std::string& png_path, const std::string& title) {
  if (rows.empty()) throw std::invalid_argument(png_path + ": no training log rows to plot");
  cv::Mat image(520, 1100, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_step = 1, min_loss = 1e9, max_loss = -1e9;
  for (const TrainingLogRow& row : rows) {
    max_step = std::max(max_step, static_cast<double>(row.step));
    for (double loss : {row.loss, row.loss_coarse})
      if (std::isfinite(loss) && loss > 0) {
        min_loss = std::min(min_loss, std::log10(loss));
        max_loss = std::max(max_loss, std::log10(loss));
      }
  }
  if (min_loss > max_loss) min_loss = -1, max_loss = 1;
  min_loss = std::floor(min_loss * 4) / 4;
  max_loss = std::max(std::ceil(max_loss * 4) / 4, min_loss + 0.25);
  const Panel losses{cv::Rect(80, 50, 440, 400), 0, max_step, min_loss, max_loss};
  const Panel accuracy{cv::Rect(630, 50, 440, 400), 0, max_step, 0.0, 1.0};
  DrawAxes(image, losses, title + ": L1 loss / depth step", "loss (log)", true);
  DrawAxes(image, accuracy, "final-stage pixels within x% of true depth", "fraction", false);

  auto series = [&](const std::string& phase, double TrainingLogRow::*field, bool log_y) {
    std::vector<std::pair<double, double>> points;
    for (const TrainingLogRow& row : rows) {
      if (row.phase != phase) continue;
      const double value = row.*field;
      points.emplace_back(row.step, log_y ? (value > 0 ? std::log10(value) : kNaN) : value);
    }
    return points;
  };
  const cv::Scalar grey(170, 170, 170), blue(200, 90, 30), red(40, 40, 210), green(40, 150, 40), orange(0, 140, 255);
  DrawSeries(image, losses, series("train", &TrainingLogRow::loss_coarse, true), grey, 1, false);
  DrawSeries(image, losses, series("train", &TrainingLogRow::loss, true), blue, 1, false);
  DrawSeries(image, losses, series("validation", &TrainingLogRow::loss_coarse, true), orange, 2, true);
  DrawSeries(image, losses, series("validation", &TrainingLogRow::loss, true), red, 2, true);
  Legend(image, losses, 0, "train loss (mean of stages)", blue);
  Legend(image, losses, 1, "train coarse loss", grey);
  Legend(image, losses, 2, "validation loss", red);
  Legend(image, losses, 3, "validation coarse loss", orange);
  DrawSeries(image, accuracy, series("validation", &TrainingLogRow::within_0_5, false), orange, 2, true);
  DrawSeries(image, accuracy, series("validation", &TrainingLogRow::within_1, false), red, 2, true);
  DrawSeries(image, accuracy, series("validation", &TrainingLogRow::within_2, false), green, 2, true);
  DrawSeries(image, accuracy, series("train", &TrainingLogRow::within_2, false), grey, 1, false);
  Legend(image, accuracy, 0, "validation within 0.5 %", orange);
  Legend(image, accuracy, 1, "validation within 1 %", red);
  Legend(image, accuracy, 2, "validation within 2 %", green);
  Legend(image, accuracy, 3, "train batch within 2 %", grey);

  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) throw std::runtime_error(png_path + ": PNG encoding failed");
  WriteFileAtomically(png_path, std::string(png.begin(), png.end()));
}

}  // namespace mvs
