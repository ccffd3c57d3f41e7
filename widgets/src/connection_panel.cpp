#include "sightline/widgets/connection_panel.hpp"

#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace sightline::gui {

QString ConnectionRequest::uri() const {
  if (transport == "direct") return QStringLiteral("sim:direct");
  if (transport == "serial") return QStringLiteral("serial:%1?baud=%2").arg(serialPort).arg(baud);
  return QStringLiteral("%1://%2:%3").arg(transport, host).arg(port);
}

// The link status read-outs: state, packet age, battery, flags, the last error.
QFormLayout* ConnectionPanel::buildStatusForm() {
  auto* info = new QFormLayout;
  state_ = new QLabel(this);
  link_ = new QLabel(tr("—"), this);
  link_->setObjectName("connection.link");
  link_->setWordWrap(true);
  age_ = new QLabel(this);
  battery_ = new QLabel(this);
  flags_ = new QLabel(this);
  error_ = new QLabel(this);
  error_->setWordWrap(true);
  error_->setStyleSheet("color:#e06060;");
  info->addRow(tr("State"), state_);
  info->addRow(tr("Link"), link_);
  info->addRow(tr("Last packet"), age_);
  info->addRow(tr("Battery"), battery_);
  info->addRow(tr("Flags"), flags_);
  info->addRow(error_);
  return info;
}

ConnectionPanel::ConnectionPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("connection");
  qRegisterMetaType<sightline::gui::ConnectionRequest>("sightline::gui::ConnectionRequest");
  auto* lay = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  protocol_ = new QComboBox(this);
  protocol_->addItem(tr("Simulator (this session)"), "simulator");
  protocol_->addItem(tr("ARCOS (Pioneer, MobileSim)"), "arcos");
  protocol_->addItem(tr("Line protocol (ros_arduino_bridge)"), "line");
  protocol_->addItem(tr("rosbridge v2 (ROS)"), "rosbridge");
  transport_ = new QComboBox(this);
  transport_->addItem(tr("direct"), "direct");
  transport_->addItem(tr("serial"), "serial");
  transport_->addItem(tr("TCP"), "tcp");
  transport_->addItem(tr("UDP"), "udp");
  transport_->addItem(tr("WebSocket"), "ws");
  auto* portRow = new QWidget(this);
  auto* ph = new QHBoxLayout(portRow);
  ph->setContentsMargins(0, 0, 0, 0);
  ports_ = new QComboBox(portRow);
  ports_->setEditable(true);
  ports_->setMinimumContentsLength(12);
  refresh_ = new QPushButton(tr("Refresh"), portRow);
  ph->addWidget(ports_, 1);
  ph->addWidget(refresh_);
  baud_ = new QSpinBox(this);
  baud_->setRange(1200, 4000000);
  baud_->setValue(115200);
  host_ = new QLineEdit("127.0.0.1", this);
  tcpPort_ = new QSpinBox(this);
  tcpPort_->setRange(1, 65535);
  tcpPort_->setValue(8101);
  form->addRow(tr("Protocol"), protocol_);
  form->addRow(tr("Transport"), transport_);
  form->addRow(tr("Serial port"), portRow);
  form->addRow(tr("Baud"), baud_);
  form->addRow(tr("Host"), host_);
  form->addRow(tr("Port"), tcpPort_);
  lay->addLayout(form);

  auto* buttons = new QHBoxLayout;
  connect_ = new QPushButton(tr("Connect"), this);
  disconnect_ = new QPushButton(tr("Disconnect"), this);
  buttons->addWidget(connect_);
  buttons->addWidget(disconnect_);
  lay->addLayout(buttons);

  lay->addLayout(buildStatusForm());
  lay->addStretch(1);

  for (QWidget* w : std::initializer_list<QWidget*>{protocol_, transport_, ports_, refresh_, connect_, disconnect_})
    w->setFocusPolicy(Qt::ClickFocus);
  connect(protocol_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) {
    const QString p = protocol_->currentData().toString();
    // Sensible transport for each protocol; the user may still change it.
    const QString t = p == "simulator" ? "direct" : p == "rosbridge" ? "ws" : p == "arcos" ? "tcp" : "serial";
    transport_->setCurrentIndex(transport_->findData(t));
    if (p == "rosbridge") tcpPort_->setValue(9090);
    else if (p == "arcos") tcpPort_->setValue(8101);
    updateEnabled();
  });
  connect(transport_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) { updateEnabled(); });
  connect(refresh_, &QPushButton::clicked, this, &ConnectionPanel::refreshPorts);
  connect(connect_, &QPushButton::clicked, this, [this] { emit connectRequested(request()); });
  connect(disconnect_, &QPushButton::clicked, this, &ConnectionPanel::disconnectRequested);
  showStatus(RobotStatus{});
  updateEnabled();
}

void ConnectionPanel::setPortLister(std::function<std::vector<SerialPortEntry>()> lister) {
  lister_ = std::move(lister);
  refreshPorts();
}

void ConnectionPanel::refreshPorts() {
  const QString keep = ports_->currentText();
  ports_->clear();
  if (lister_)
    for (const auto& e : lister_()) {
      QString label = e.name;
      if (!e.description.isEmpty()) label += " — " + e.description;
      if (!e.usbId.isEmpty()) label += " [" + e.usbId + "]";
      ports_->addItem(label, e.name);
    }
  const int i = ports_->findData(keep);
  if (i >= 0) ports_->setCurrentIndex(i);
  else if (!keep.isEmpty()) ports_->setEditText(keep);
}

ConnectionRequest ConnectionPanel::request() const {
  ConnectionRequest r;
  r.protocol = protocol_->currentData().toString();
  r.transport = transport_->currentData().toString();
  const int i = ports_->currentIndex();
  r.serialPort = (i >= 0 && ports_->itemText(i) == ports_->currentText()) ? ports_->itemData(i).toString()
                                                                           : ports_->currentText().trimmed();
  r.baud = baud_->value();
  r.host = host_->text().trimmed();
  r.port = tcpPort_->value();
  return r;
}

void ConnectionPanel::setRequest(const ConnectionRequest& r) {
  const QSignalBlocker b(protocol_);
  protocol_->setCurrentIndex(std::max(0, protocol_->findData(r.protocol)));
  transport_->setCurrentIndex(std::max(0, transport_->findData(r.transport)));
  const int i = ports_->findData(r.serialPort);
  if (i >= 0) ports_->setCurrentIndex(i);
  else ports_->setEditText(r.serialPort);
  baud_->setValue(r.baud);
  host_->setText(r.host);
  tcpPort_->setValue(r.port);
  updateEnabled();
}

void ConnectionPanel::updateEnabled() {
  const QString t = transport_->currentData().toString();
  const bool serial = t == "serial", net = t == "tcp" || t == "udp" || t == "ws";
  ports_->setEnabled(serial);
  refresh_->setEnabled(serial);
  baud_->setEnabled(serial);
  host_->setEnabled(net);
  tcpPort_->setEnabled(net);
  const bool up = status_.state == LinkState::Connected || status_.state == LinkState::Connecting ||
                  status_.state == LinkState::Lost;
  connect_->setEnabled(!up);
  disconnect_->setEnabled(up);
}

void ConnectionPanel::showStatus(const RobotStatus& s, const QString& link) {
  status_ = s;
  link_->setText(link.isEmpty() ? tr("—") : link);
  QString st = QString::fromUtf8(toString(s.state));
  if (!s.robotName.empty()) st += " — " + QString::fromStdString(s.robotName);
  state_->setText(st);
  const char* colour = s.state == LinkState::Connected ? "#60d060" : s.state == LinkState::Lost ? "#e06060" : "#d0d060";
  state_->setStyleSheet(QStringLiteral("font-weight:bold;color:%1;").arg(colour));
  age_->setText(s.lastPacketAge_s < 0 ? tr("never") : tr("%1 ms ago").arg(s.lastPacketAge_s * 1000.0, 0, 'f', 0));
  battery_->setText(s.battery_v > 0 ? tr("%1 V").arg(s.battery_v, 0, 'f', 1) : tr("—"));
  QStringList f;
  f << (s.motorsEnabled ? tr("motors on") : tr("motors off"));
  if (s.bumped) f << tr("BUMPER");
  if (s.stalled) f << tr("STALL");
  flags_->setText(f.join(", "));
  error_->setText(QString::fromStdString(s.error));
  updateEnabled();
}

}  // namespace sightline::gui
