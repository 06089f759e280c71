// A small live chart for the console (QPainter): series of (x, y) as lines or markers, axes
// with ticks, a legend, an optional vertical cursor. The report's ChartSeries feed it, so the
// console's curves are the report's (reports/store_series.h). Internal to app/console.
#pragma once

#include <QWidget>

#include <string>
#include <vector>

#include "reports/chart.h"

namespace tubescope::console {

class ChartWidget : public QWidget {
  Q_OBJECT

 public:
  explicit ChartWidget(QString title, QString x_title, QString y_title, QWidget* parent = nullptr);
  // `dimmed`: names of series drawn faint (e.g. "uncorrected"); cursor_x < 0: none.
  void SetSeries(std::vector<ChartSeries> series, std::vector<std::string> dimmed = {},
                 double cursor_x = -1.);
  const std::vector<ChartSeries>& series() const { return series_; }
  QSize sizeHint() const override { return {420, 240}; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  QString title_, x_title_, y_title_;
  std::vector<ChartSeries> series_;
  std::vector<std::string> dimmed_;
  double cursor_x_ = -1.;
};

}  // namespace tubescope::console
